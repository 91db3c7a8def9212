"""Which weak mask should the fallback ground? Precision of the runtime's fallback pick, rule by rule.

    python benchmarks/bench_fallback_choice.py --data D --checkpoint benchmarks/weights/maskrcnn_4000 [--limit N]
        [--cache /tmp/fallback_dets.npz]

When no mask of the asked-for class reaches the score threshold (0.5), the grounder takes that class's
most confident mask at the fallback score (0.1) or more (``Grounder.ground``). For every frame of the
split and every movable class, asked for whether or not it is in view, this prints what such a pick
lands on under each rule: a true instance of the class (mask IoU >= 0.5), something else, or no pick
(when the class is in view: a miss; when it is not: the right answer). Rules:

- ``best``: the most confident weak mask (the runtime's rule before this benchmark);
- ``explained``: the same, among the weak masks that no confident (>= the threshold) mask of another
  class covers for half their pixels or more (a 0.1 "bottle" on the trash can the detector is sure of);
- ``size``: the most confident weak mask not larger in the world than the class ever is: the mask's back-projected
  extent (the 90th percentile distance from its median point, both ways) over the class's largest in
  the train split's ground truth times ``--size-slack`` (1.5);
- ``explained+size``: both;
- ``by a fixture``: ``explained`` with only confident fixture masks counting (``, 0.8``: covering 80%).

Detections are cached (``--cache``) so the rules can be compared again without the model.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402

from sim.camera import backproject  # noqa: E402
from train.vision.detection import Detection  # noqa: E402


def mask_extent(mask: np.ndarray, depth: np.ndarray, K: np.ndarray, T: np.ndarray) -> float:
    """How large, in metres, the thing under ``mask`` is: twice the 90th-percentile distance of its
    back-projected points from their median (edge pixels that bleed onto the background count little);
    0 when the mask has no valid depth."""
    p = backproject(depth, K, T, mask)
    if len(p) == 0:
        return 0.0
    return 2.0 * float(np.percentile(np.linalg.norm(p - np.median(p, axis=0), axis=1), 90))


def explained_by_other(
    det: Detection,
    detections: list[Detection],
    score_threshold: float,
    cover: float = 0.5,
    among: set[str] | None = None,
) -> bool:
    """Whether a confident mask (``score_threshold`` or more) of another class (of ``among`` when given)
    covers ``cover`` or more of ``det``'s pixels: a weak "bottle" on the trash can the detector is sure
    of is the trash can."""
    area = det.area
    if area == 0:
        return False
    return any(
        d.label != det.label
        and (among is None or d.label in among)
        and d.score >= score_threshold
        and np.logical_and(d.mask, det.mask).sum() >= cover * area
        for d in detections
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", required=True, help="a beast-render-vision out_dir")
    ap.add_argument("--checkpoint", required=True, help="packaged weights (runtime_dir)")
    ap.add_argument("--split", default="test")
    ap.add_argument("--limit", type=int, default=0, help="the first N frames of the split (0: all)")
    ap.add_argument("--proposals", type=int, default=300)
    ap.add_argument("--threshold", type=float, default=0.5)
    ap.add_argument("--fallback", type=float, default=0.1)
    ap.add_argument("--size-slack", type=float, default=1.5, help="the size rule's bound over the class's largest")
    ap.add_argument("--cache", default="", help="an .npz of the detections (written when missing)")
    args = ap.parse_args(argv)
    from eval.vision_metrics import iou
    from runtime.grounding import MaskRCNNBackend, vision_classes
    from sim.ontology import default_ontology
    from train.vision.render_dataset import VisionDatasetError, load_split

    if not (Path(args.checkpoint) / "config.json").is_file():
        print(
            f"bench_fallback_choice: error: no config.json in {args.checkpoint}; give packaged weights",
            file=sys.stderr,
        )
        return 2
    movables = [c for c in vision_classes() if c in default_ontology().kinds["movable"]]
    fixtures = {c for c in vision_classes() if c in default_ontology().kinds["fixture"]}
    try:
        frames, _ = load_split(args.data, args.split, args.limit)
        train, _ = load_split(args.data, "train", 400)  # the largest each class is in its ground truth
    except (VisionDatasetError, FileNotFoundError) as e:
        print(f"bench_fallback_choice: error: {e}", file=sys.stderr)
        return 2
    cache = Path(args.cache) if args.cache else None
    if cache is not None and cache.is_file():
        z = np.load(cache, allow_pickle=True)
        per_frame = [
            [Detection(str(lb), float(s), np.unpackbits(m)[: h * w].reshape(h, w).astype(bool)) for lb, s, m in f]
            for f, (h, w) in zip(z["dets"], z["shapes"], strict=True)
        ]
    else:
        backend = MaskRCNNBackend(args.checkpoint, "cpu", vision_classes(), args.fallback, args.proposals)
        per_frame = []
        for k, fr in enumerate(frames):
            per_frame.append(backend.detect(fr))
            if k % 20 == 0:
                print(f"  detected {k + 1}/{len(frames)} frames", file=sys.stderr, flush=True)
        if cache is not None:
            dets = np.empty(len(per_frame), dtype=object)
            dets[:] = [[(d.label, d.score, np.packbits(d.mask.ravel())) for d in f] for f in per_frame]
            shapes = np.asarray([fr.rgb.shape[:2] for fr in frames])
            np.savez(cache, dets=dets, shapes=shapes)
    # the largest each class is in the train split's ground truth
    largest: dict[str, float] = defaultdict(float)
    for fr in train:
        for inst, cls in fr.classes.items():
            m = fr.mask_of(inst)
            if cls in movables and m.sum() >= 20 and fr.depth is not None:
                largest[cls] = max(largest[cls], mask_extent(m, fr.depth, fr.K, fr.T_world_cam))
    rules = ["best", "size", "explained", "explained+size", "by a fixture", "by a fixture, 0.8"]
    out: dict[str, Counter] = {r: Counter() for r in rules}
    for fr, dets in zip(frames, per_frame, strict=True):
        for cls in movables:
            gts = [fr.mask_of(i) for i, c in fr.classes.items() if c == cls and fr.mask_of(i).sum() >= 4]
            if any(d.label == cls and d.score >= args.threshold for d in dets):
                continue  # the paper's rule grounds it; the fallback is not asked
            weak = [d for d in dets if d.label == cls and d.score >= args.fallback and d.area > 0]
            pools = {
                "best": weak,
                "explained": [d for d in weak if not explained_by_other(d, dets, args.threshold)],
            }

            def plausible(d: Detection, cls: str = cls, fr: Any = fr) -> bool:
                if fr.depth is None or cls not in largest:
                    return True
                return mask_extent(d.mask, fr.depth, fr.K, fr.T_world_cam) <= args.size_slack * largest[cls]

            pools["size"] = [d for d in weak if plausible(d)]
            pools["explained+size"] = [d for d in pools["explained"] if plausible(d)]
            pools["by a fixture"] = [d for d in weak if not explained_by_other(d, dets, args.threshold, among=fixtures)]
            pools["by a fixture, 0.8"] = [
                d for d in weak if not explained_by_other(d, dets, args.threshold, 0.8, among=fixtures)
            ]
            for r in rules:
                pick = max(pools[r], key=lambda d: d.score, default=None)
                if pick is None:
                    out[r]["miss" if gts else "none, right"] += 1
                elif any(iou(pick.mask, g) >= 0.5 for g in gts):
                    out[r]["right"] += 1
                else:
                    out[r]["wrong, in view" if gts else "wrong, not in view"] += 1
    print(f"{len(frames)} {args.split} frames of {args.data}; {args.checkpoint}; fallback {args.fallback}")
    print("class sizes (m, train GT): " + ", ".join(f"{c} {v:.2f}" for c, v in sorted(largest.items())))
    print()
    keys = ["right", "wrong, in view", "miss", "wrong, not in view", "none, right"]
    print("| rule | " + " | ".join(keys) + " | precision of a pick |")
    print("|---|" + "---:|" * (len(keys) + 1))
    for r in rules:
        c = out[r]
        picks = c["right"] + c["wrong, in view"] + c["wrong, not in view"]
        print(f"| {r} | " + " | ".join(str(c[k]) for k in keys) + f" | {c['right'] / max(picks, 1):.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
