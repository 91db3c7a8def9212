"""Grounding an object symbol in the camera image: which mask the BEAST agent acts on.

    grounder = Grounder.from_config()                     # conf/runtime/vision.yaml: backend, thresholds
    result = grounder.ground(observation, "mug", "pick up the red mug furthest from you")
    world.execute([("pickup", result.detection.mask)])    # the Arena resolves the mask by IoU

Steps (paper Section 3.5, plus the spatial expressions it lists as a failure):

1. the backend proposes masks: ``maskrcnn`` (the trained model) or ``oracle`` (the world's
   ground-truth instance segmentation), behind one :class:`VisionBackend` interface;
2. candidates are the masks of the requested class with at least ``score_threshold`` confidence;
3. a colour said in the instruction keeps the candidates whose HSV vote gives that colour;
4. a spatial expression picks one: ``furthest``/``closest`` (median depth of the mask),
   ``left``/``right`` (mask centroid), ``on the <Y>`` (3-D: the candidate's lowest points rest on
   the top of a mask of class Y, its centre over Y);
5. otherwise the largest remaining mask (the paper's rule: probably the closest).

No candidate gives an empty result with a reason, never an exception; a frame of the wrong shape
is a :class:`VisionInputError` with one line.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np
import yaml

from train.vision.classes import class_of, vision_classes
from train.vision.detection import Detection, VisionInputError, check_mask, check_rgb

CONF_DIR = Path(__file__).resolve().parent.parent / "conf" / "runtime"


# -- colour ---------------------------------------------------------------------------------------
@dataclass
class ColourTable:
    """HSV ranges per colour (OpenCV units), checked in ``order``; see conf/runtime/colours.yaml."""

    order: list[str]
    ranges: dict[str, list[dict[str, tuple[int, int]]]]
    min_fraction: float = 0.3
    white_lit: dict[str, float] | None = None  # the lit-face rule for white in shade (colours.yaml)

    @classmethod
    def load(cls, path: str | Path | None = None) -> ColourTable:
        raw = yaml.safe_load(Path(path or CONF_DIR / "colours.yaml").read_text())
        ranges = {c: [{k: tuple(v) for k, v in r.items()} for r in rs] for c, rs in raw["colours"].items()}
        unknown = [c for c in raw["order"] if c not in ranges]
        if unknown:
            raise ValueError(f"colours.yaml: order names colours without ranges: {unknown}")
        lit = raw.get("white_lit")
        return cls(
            list(raw["order"]),
            ranges,
            float(raw.get("min_fraction", 0.3)),
            {k: float(v) for k, v in lit.items()} if lit else None,
        )

    @property
    def names(self) -> list[str]:
        return list(self.order)


def colour_votes(rgb: np.ndarray, mask: np.ndarray, table: ColourTable) -> dict[str, int]:
    """Pixels of ``mask`` per colour (each pixel votes for the first colour in order that holds it)."""
    import cv2

    rgb = check_rgb(rgb)
    mask = check_mask(mask, rgb.shape[:2])
    px = rgb[mask]
    if px.size == 0:
        return {}
    hsv = cv2.cvtColor(px.reshape(-1, 1, 3), cv2.COLOR_RGB2HSV).reshape(-1, 3).astype(np.int32)
    free = np.ones(len(hsv), bool)
    votes = {}
    for name in table.order:
        hit = np.zeros(len(hsv), bool)
        for r in table.ranges[name]:
            ok = np.ones(len(hsv), bool)
            for ch, k in (("h", 0), ("s", 1), ("v", 2)):
                if ch in r:
                    lo, hi = r[ch]
                    ok &= (hsv[:, k] >= lo) & (hsv[:, k] <= hi)
            hit |= ok
        hit &= free
        votes[name] = int(hit.sum())
        free &= ~hit
    return votes


def detect_colour(rgb: np.ndarray, mask: np.ndarray, table: ColourTable | None = None) -> str | None:
    """The colour most of the mask's pixels vote for, or None (empty mask, or no colour has ``min_fraction``)."""
    table = table or ColourTable.load()
    votes = colour_votes(rgb, mask, table)
    total = int(np.asarray(mask).astype(bool).sum())
    if not votes or total == 0:
        return None
    lit = table.white_lit
    if lit and "white" in votes and _lit_white(rgb, mask, lit):
        return "white"
    best = max(votes, key=lambda c: votes[c])
    return best if votes[best] >= table.min_fraction * total else None


def _lit_white(rgb: np.ndarray, mask: np.ndarray, lit: dict[str, float]) -> bool:
    """Mostly unsaturated, and its brightest (lit) faces as bright as white: white, though shaded."""
    import cv2

    px = check_rgb(rgb)[np.asarray(mask, bool)]
    hsv = cv2.cvtColor(px.reshape(-1, 1, 3), cv2.COLOR_RGB2HSV).reshape(-1, 3)
    unsat = hsv[hsv[:, 1] <= lit["max_saturation"]]
    if len(unsat) < lit["min_unsaturated"] * len(hsv) or len(unsat) == 0:
        return False
    return bool(np.percentile(unsat[:, 2], lit["percentile"]) >= lit["min_value"])


def parse_colour(text: str, colours: list[str]) -> str | None:
    """The colour word in an instruction ("grey" counts as gray), or None."""
    words = re.findall(r"[a-z]+", text.lower())
    words = ["gray" if w == "grey" else w for w in words]
    for w in words:
        if w in colours:
            return w
    return None


# -- spatial referring expressions -----------------------------------------------------------------
@dataclass
class Referring:
    relation: str | None = None  # far, near, left, right, on
    anchor: str | None = None  # the class after "on"/"in" ("the one on the plate": plate)


_RELATIONS = [
    ("far", r"\b(furthest|farthest|further|farther|far)\b"),
    ("near", r"\b(closest|nearest|closer|nearer|near)\b"),
    ("left", r"\b(left|leftmost)\b"),
    ("right", r"\b(right|rightmost)\b"),
]


def parse_referring(text: str, classes: list[str] | None = None) -> Referring:
    """The spatial relation of an instruction: ``the mug furthest from you`` -> far; ``on the plate`` -> on plate."""
    t = text.lower()
    classes = classes or vision_classes()
    names = sorted(classes, key=len, reverse=True)
    words = "|".join(re.escape(c.replace("_", sep)) for c in names for sep in (" ", "_"))
    m = re.search(rf"\b(?:on top of|on|in|inside|from)\s+(?:the|a|an|that|this)\s+({words})\b", t)
    if m and not t[m.start() :].startswith("from"):
        return Referring("on", m.group(1).replace(" ", "_"))
    for name, pattern in _RELATIONS:
        if re.search(pattern, t):
            return Referring(name)
    return Referring()


def _points(det: Detection, depth: np.ndarray, K: np.ndarray, T: np.ndarray) -> np.ndarray:
    from sim.camera import backproject

    return backproject(depth, K, T, det.mask)


def _median_depth(det: Detection, depth: np.ndarray | None) -> float:
    if depth is None:
        return 1.0 / max(det.area, 1)  # no depth: the larger mask is the closer one
    d = depth[det.mask]
    d = d[(d > 0) & (d < 50)]
    return float(np.median(d)) if d.size else float("inf")


def resolve_spatial(
    candidates: list[Detection],
    ref: Referring,
    detections: list[Detection],
    depth: np.ndarray | None = None,
    K: np.ndarray | None = None,
    T_world_cam: np.ndarray | None = None,
    score_threshold: float = 0.0,
    on_tolerance: float = 0.06,
) -> Detection | None:
    """The candidate the expression picks (None when it holds for none of them)."""
    if not candidates:
        return None
    if ref.relation in ("far", "near"):
        key = [_median_depth(c, depth) for c in candidates]
        return candidates[int(np.argmax(key) if ref.relation == "far" else np.argmin(key))]
    if ref.relation in ("left", "right"):
        xs = [float(np.nonzero(c.mask)[1].mean()) for c in candidates]
        return candidates[int(np.argmin(xs) if ref.relation == "left" else np.argmax(xs))]
    if ref.relation == "on":
        anchors = [d for d in detections if d.label == ref.anchor and d.score >= score_threshold]
        fits = [
            c
            for c in candidates
            if any(_rests_on(c, a, depth, K, T_world_cam, on_tolerance) for a in anchors if a is not c)
        ]
        return max(fits, key=lambda d: d.area) if fits else None
    return max(candidates, key=lambda d: d.area)


def _rests_on(
    obj: Detection, anchor: Detection, depth: np.ndarray | None, K: np.ndarray | None, T: np.ndarray | None, tol: float
) -> bool:
    if depth is not None and K is not None and T is not None:
        po, pa = _points(obj, depth, K, T), _points(anchor, depth, K, T)
        if len(po) and len(pa):
            lo, hi = pa[:, :2].min(0) - tol, pa[:, :2].max(0) + tol
            centre = np.median(po[:, :2], axis=0)
            top = np.percentile(pa[:, 2], 95)
            return bool(np.all(centre >= lo) and np.all(centre <= hi) and np.percentile(po[:, 2], 5) >= top - tol)
    # 2-D: the object's bottom edge lies within the anchor's box and its centre over the anchor's columns
    ys, xs = np.nonzero(obj.mask)
    ay, ax = np.nonzero(anchor.mask)
    if not len(ys) or not len(ay):
        return False
    return bool(ay.min() - 1 <= ys.max() <= ay.max() + 1 and ax.min() <= xs.mean() <= ax.max())


# -- backends --------------------------------------------------------------------------------------
class VisionBackend(Protocol):
    name: str

    def detect(self, observation: Any) -> list[Detection]: ...


class OracleBackend:
    """Ground-truth segmentation from the observation (``instance`` map + ``instance_ids``), score 1."""

    name = "oracle"

    def __init__(self, classes: list[str] | None = None, min_pixels: int = 4):
        self.classes, self.min_pixels = classes or vision_classes(), int(min_pixels)

    def detect(self, observation: Any) -> list[Detection]:
        inst = np.asarray(observation.instance)
        check_rgb(observation.rgb)
        if inst.shape != np.asarray(observation.rgb).shape[:2]:
            raise VisionInputError(
                f"instance map of shape {inst.shape} does not match the image {observation.rgb.shape}"
            )
        out = []
        ids = list(observation.instance_ids)
        counts = np.bincount(inst[inst >= 0].ravel(), minlength=len(ids)) if inst.size else np.zeros(len(ids), int)
        for i in np.nonzero(counts >= self.min_pixels)[0]:
            cls = class_of(ids[i], self.classes)
            if cls is not None:
                out.append(Detection(cls, 1.0, inst == i, ids[i]))
        return out


class MaskRCNNBackend:
    """The trained Mask R-CNN (weights and class list from a checkpoint directory)."""

    name = "maskrcnn"

    def __init__(
        self,
        checkpoint_dir: str | Path,
        device: str = "cpu",
        classes: list[str] | None = None,
        min_score: float | None = None,
        proposals: int | None = None,
    ):
        from train.vision.modeling_maskrcnn import VisionModel, proposal_count

        self.model = VisionModel.from_pretrained(checkpoint_dir, class_names=classes, device=device)
        self.classes = list(self.model.config.class_names)
        # detections below this are never returned (None: the model's own eval threshold, for metrics);
        # the runtime passes the lowest score its grounder uses, so no mask is computed for less
        self.min_score = None if min_score is None else float(min_score)
        self.proposals = proposal_count(proposals)  # None: the model's own count

    def detect(self, observation: Any) -> list[Detection]:
        rgb = check_rgb(getattr(observation, "rgb", observation))
        return self.model.predict([rgb], score_threshold=self.min_score, proposals=self.proposals)[0]


def load_vision_config(path: str | Path | None = None) -> dict[str, Any]:
    return yaml.safe_load(Path(path or CONF_DIR / "vision.yaml").read_text())


def make_backend(cfg: dict[str, Any] | None = None) -> VisionBackend:
    cfg = cfg or load_vision_config()
    name = cfg.get("backend", "oracle")
    if name == "oracle":
        return OracleBackend(min_pixels=int(cfg.get("min_pixels", 4)))
    if name == "maskrcnn":
        scores = [cfg["score_threshold"], cfg.get("fallback_score_threshold")]
        lowest = min(float(x) for x in scores if x is not None)
        proposals = cfg.get("proposals")
        return MaskRCNNBackend(
            cfg["checkpoint_dir"], str(cfg.get("device", "cpu")), vision_classes(), lowest, proposals
        )
    raise ValueError(f"unknown vision backend {name!r}; use maskrcnn or oracle")


FROM_TEXT = object()  # Grounder.ground: read the colour from the instruction


# -- the grounder ----------------------------------------------------------------------------------
@dataclass
class GroundingResult:
    detection: Detection | None
    candidates: list[Detection] = field(default_factory=list)
    colour: str | None = None
    relation: Referring = field(default_factory=Referring)
    reason: str = ""

    @property
    def found(self) -> bool:
        return self.detection is not None


def choose_mask(
    detections: list[Detection],
    target: str,
    score_threshold: float = 0.5,
    colour: str | None = None,
    rgb: np.ndarray | None = None,
    table: ColourTable | None = None,
) -> Detection | None:
    """The paper's rule: among the confident masks of ``target`` (of ``colour`` if given), the largest."""
    cands = candidates_of(detections, target, score_threshold, colour, rgb, table)
    return max(cands, key=lambda d: d.area) if cands else None


def candidates_of(
    detections: list[Detection],
    target: str,
    score_threshold: float = 0.5,
    colour: str | None = None,
    rgb: np.ndarray | None = None,
    table: ColourTable | None = None,
) -> list[Detection]:
    cands = [d for d in detections if d.label == target and d.score >= score_threshold and d.area > 0]
    if colour is not None and rgb is not None:
        table = table or ColourTable.load()
        cands = [d for d in cands if detect_colour(rgb, d.mask, table) == colour]
    return cands


class Grounder:
    def __init__(
        self,
        backend: VisionBackend,
        colours: ColourTable | None = None,
        score_threshold: float = 0.5,
        on_tolerance: float = 0.06,
        fallback_threshold: float | None = None,
    ):
        self.backend, self.colours = backend, colours or ColourTable.load()
        self.score_threshold, self.on_tolerance = float(score_threshold), float(on_tolerance)
        # no mask of the asked-for class at score_threshold: its most confident one at this score or more
        self.fallback_threshold = None if fallback_threshold is None else float(fallback_threshold)

    @classmethod
    def from_config(cls, path: str | Path | None = None, **overrides: Any) -> Grounder:
        cfg = {**load_vision_config(path), **overrides}
        colours_path = Path(path).parent / cfg["colours"] if path else CONF_DIR / cfg.get("colours", "colours.yaml")
        return cls(
            make_backend(cfg),
            ColourTable.load(colours_path),
            cfg["score_threshold"],
            cfg["on_tolerance_m"],
            cfg.get("fallback_score_threshold"),
        )

    def ground(
        self,
        observation: Any,
        target: str,
        instruction: str = "",
        detections: list[Detection] | None = None,
        colour: str | None | object = FROM_TEXT,
        referring: Referring | None = None,
    ) -> GroundingResult:
        """The mask of ``target`` the instruction refers to in this observation (empty result when none).

        ``colour`` and ``referring`` default to what the instruction says; the agent passes them
        explicitly when an instruction names several objects (the colour belongs to one of them)."""
        rgb = check_rgb(observation.rgb)
        if rgb.shape[0] * rgb.shape[1] == 0:
            return GroundingResult(None, reason="empty frame")
        dets = self.backend.detect(observation) if detections is None else detections
        if colour is FROM_TEXT:
            colour = parse_colour(instruction, self.colours.names)
        ref = parse_referring(instruction) if referring is None else referring
        cands = candidates_of(dets, target, self.score_threshold, colour, rgb, self.colours)
        low = self.fallback_threshold
        if not cands and low is not None and low < self.score_threshold:
            # the detector sees it but is unsure of the class (small objects): we know what we look for,
            # so its most confident mask of that class counts, and only that one
            weak = candidates_of(dets, target, low, colour, rgb, self.colours)
            if weak and ref.relation is None:
                best = max(weak, key=lambda d: d.score)
                return GroundingResult(best, [best], colour, ref, f"fallback: best {target} below the threshold")
        if not cands:
            what = f"{colour} {target}" if colour else target
            return GroundingResult(None, [], colour, ref, f"no confident {what} mask in view")
        if ref.relation is None:
            return GroundingResult(max(cands, key=lambda d: d.area), cands, colour, ref, "largest mask")
        pick = resolve_spatial(
            cands,
            ref,
            dets,
            getattr(observation, "depth", None),
            getattr(observation, "K", None),
            getattr(observation, "T_world_cam", None),
            self.score_threshold,
            self.on_tolerance,
        )
        if pick is None:
            return GroundingResult(None, cands, colour, ref, f"no {target} {ref.relation} {ref.anchor or ''}".strip())
        return GroundingResult(pick, cands, colour, ref, f"spatial: {ref.relation}")
