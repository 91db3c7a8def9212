"""Perception: RGB-D views -> instance masks (a vision backend) -> per-instance world-frame point clouds.

Views come from the robot's head camera (``World.observe``) and from a virtual wrist camera that
the explorer places within reach of the base (the paper's "move wrist camera to [position]"
primitive; ``sim`` has no posable wrist camera yet, so it is rendered here with a free MuJoCo
camera over the world's model). Masks come from a :class:`VisionBackend`; ``oracle`` reads the
ground-truth geom segmentation and maps it to scene instances, splitting door and drawer handles
out as parts (``cabinet_handle``), which the world's instance table does not do.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from sim.camera import backproject, new_renderer, point_cloud, render_look_at, robot_geom_ids  # noqa: E402
from sim.objects import instance_symbol  # noqa: E402

if TYPE_CHECKING:  # pragma: no cover
    from sim.world import World

HANDLE_GEOMS = ("door_handle", "pull_handle")


@dataclass
class View:
    """One RGB-D view with its camera; ``gt_instance`` indexes ``gt_ids`` (-1 none), for the oracle only."""

    name: str
    rgb: np.ndarray
    depth: np.ndarray
    K: np.ndarray
    T_world_cam: np.ndarray
    gt_instance: np.ndarray
    gt_ids: list[str]


@dataclass
class Detection:
    """An instance mask: ontology label (``cup``, ``handle``, ``button``), score, optional track hint."""

    label: str
    mask: np.ndarray
    score: float = 1.0
    hint: str | None = None  # a stable instance id when the backend knows one (oracle)


@dataclass
class InstanceCloud:
    """A detection lifted to 3D: world-frame points (downsampled by open3d)."""

    label: str
    points: np.ndarray  # (N, 3)
    hint: str | None
    view: str
    colour: np.ndarray = field(default_factory=lambda: np.zeros(3))
    colour_name: str | None = None  # the mask's colour word (runtime.grounding's HSV table), None when unsure
    score: float = 1.0  # the detector's confidence in the mask (the oracle's: 1)


class VisionBackend(Protocol):
    name: str

    def detect(self, view: View) -> list[Detection]: ...


def part_label(instance: str) -> str:
    """The ontology-ish label of an instance id: ``cabinet_handle`` -> ``handle``, ``cup_2`` -> ``cup``."""
    if instance.endswith("_handle"):
        return "handle"
    if instance.endswith("_start"):
        return "button"
    return instance_symbol(instance)


_RENDERERS: dict[tuple[int, int], mujoco.Renderer] = {}


def _renderer(model: mujoco.MjModel, size: int) -> mujoco.Renderer:
    """One renderer (GL context) per model and size, reused across explorers."""
    key = (id(model), size)
    if key not in _RENDERERS:
        _RENDERERS[key] = new_renderer(model, size, size)
    return _RENDERERS[key]


class OracleVision:
    """Ground-truth masks from the world's segmentation (every instance with enough pixels)."""

    name = "oracle"

    def __init__(self, min_pixels: int = 8):
        self.min_pixels = min_pixels

    def detect(self, view: View) -> list[Detection]:
        out = []
        counts = np.bincount(view.gt_instance[view.gt_instance >= 0].ravel(), minlength=len(view.gt_ids))
        for idx in np.nonzero(counts >= self.min_pixels)[0]:
            inst = view.gt_ids[idx]
            out.append(Detection(part_label(inst), view.gt_instance == idx, 1.0, inst))
        return out


class LearnedVision:
    """The trained Mask R-CNN (``beast-train-vision``) behind the explorer's interface: no instance
    hints, so memory merges its detections by voxel overlap and label alone."""

    name = "maskrcnn"

    def __init__(self, model: Any, score_threshold: float = 0.5, proposals: int | None = None):
        from train.vision.modeling_maskrcnn import proposal_count

        self.model, self.score_threshold = model, float(score_threshold)
        self.proposals = proposal_count(proposals)  # None: the model's own count
        self.focus: dict[str, float] = {}  # label -> a lower threshold for what is being searched for

    @classmethod
    def from_checkpoint(
        cls, checkpoint_dir: str, score_threshold: float = 0.5, device: str = "cpu", proposals: int | None = None
    ) -> LearnedVision:
        from train.vision.modeling_maskrcnn import VisionModel

        return cls(VisionModel.from_pretrained(checkpoint_dir, device=device), score_threshold, proposals)

    def detect(self, view: View) -> list[Detection]:
        thr, focus = self.score_threshold, self.focus
        rgb = np.ascontiguousarray(view.rgb)
        dets = self.model.predict([rgb], score_threshold=min([thr, *focus.values()]), proposals=self.proposals)[0]
        return [Detection(d.label, d.mask, float(d.score)) for d in dets if d.score >= focus.get(d.label, thr)]


def make_backend(name: str, cfg: dict[str, Any]) -> VisionBackend:
    if name == "oracle":
        return OracleVision(int(cfg["vision"]["min_pixels"]))
    if name == "maskrcnn":
        v = cfg["vision"]
        thr, proposals = float(v.get("score_threshold", 0.5)), v.get("proposals")
        return LearnedVision.from_checkpoint(str(v["checkpoint_dir"]), thr, proposals=proposals)
    raise ValueError(f"unknown vision backend {name!r}; use oracle or maskrcnn")


class Perception:
    """Renders views of a world and turns them into instance clouds through a vision backend."""

    def __init__(self, world: World, cfg: dict[str, Any], backend: VisionBackend | None = None):
        self.world = world
        self.cfg = cfg
        self.backend = backend or make_backend(cfg["vision"]["backend"], cfg)
        self.size = int(cfg["camera"]["size"])
        self.voxel = float(cfg["memory"]["voxel_size"])
        self._colours = None  # the colour table, loaded on first use
        self._bind()

    def _bind(self) -> None:
        w = self.world
        m = w.m
        self._model = m
        # the wrist camera does not see the robot itself (its arm would fill every scan view)
        self._robot_geoms = robot_geom_ids(m)
        m.vis.global_.offwidth = max(m.vis.global_.offwidth, self.size)
        m.vis.global_.offheight = max(m.vis.global_.offheight, self.size)
        self.option = mujoco.MjvOption()
        self.option.geomgroup[0] = 0
        self.option.sitegroup[:] = 0
        # instance table: the world's, plus one handle part per fixture that has one
        self.ids = list(w.instance_ids)
        self.geom_instance = w.geom_instance.copy()
        for name, fx in w.env.fixtures.items():
            gids = [
                g
                for g in range(m.ngeom)
                if m.geom(g).name.startswith(fx.naming_prefix + HANDLE_GEOMS[0])
                or m.geom(g).name.startswith(fx.naming_prefix + HANDLE_GEOMS[1])
            ]
            if gids:
                self.geom_instance[gids] = len(self.ids)
                self.ids.append(f"{name}_handle")

    def ensure_bound(self) -> None:
        """Re-bind after the world rebuilt its env (a bigger object pool compiles another model)."""
        if self.world.m is not self._model:
            self._bind()

    # -- views -------------------------------------------------------------------------------
    def render_at(self, eye: np.ndarray, target: np.ndarray, name: str) -> View:
        """A wrist-camera view from ``eye`` looking at ``target`` (world frame)."""
        self.ensure_bound()
        r = _renderer(self._model, self.size)
        fr = render_look_at(
            r, self._model, self.world.d, eye, target, float(self.cfg["camera"]["fovy"]), self.option, self._robot_geoms
        )
        inst = np.where(fr.geom_ids >= 0, self.geom_instance[np.maximum(fr.geom_ids, 0)], -1)
        return View(name, fr.rgb, fr.depth, fr.K, fr.T_world_cam, inst, self.ids)

    def scan_view(self, name: str) -> View:
        """The standard view ahead of the robot's base (no privileged knowledge of what is there)."""
        return self._view_ahead(name, "scan")

    def front_view(self, name: str) -> View:
        """A lower view ahead of the base: under shelf boards and into open fronts."""
        return self._view_ahead(name, "front")

    def _view_ahead(self, name: str, kind: str) -> View:
        """A view along the base's heading, placed by ``camera.<kind>_*`` in conf/explore."""
        c = self.cfg["camera"]
        x, y, yaw = self.world.base_pose()
        ahead = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        base = np.array([x, y, 0.0])
        eye = base + ahead * c[f"{kind}_forward"] + np.array([0, 0, c[f"{kind}_height"]])
        target = base + ahead * c[f"{kind}_look_ahead"] + np.array([0, 0, c[f"{kind}_look_height"]])
        return self.render_at(eye, target, name)

    def inside_view(self, fixture: str, name: str) -> View | None:
        """A view into an opened container aimed by the floor plan (the fixture's ``inside`` region),
        from its front (``World.approach_pose``): in front of a door, above a drawer. None for a
        fixture without an inside (the fuse box)."""
        w = self.world
        fx = w.env.fixtures.get(fixture)
        if fx is None or "inside" not in fx.site_names:
            return None
        inside = w.d.site(fx.name_of("inside")).xpos.copy()
        x, y, _ = w.approach_pose(fixture)  # where the floor plan puts its front, whatever side the base is on
        out = np.array([x - inside[0], y - inside[1]])
        out /= max(float(np.linalg.norm(out)), 1e-6)
        c = self.cfg["camera"]
        drawer = fixture == "drawer"
        eye = inside + np.array([out[0], out[1], 0.0]) * float(
            c["drawer_inspect_out" if drawer else "inspect_distance"]
        )
        eye[2] += float(c["drawer_inspect_above" if drawer else "inspect_above"])
        return self.render_at(self.clamp_to_reach(eye), inside, name)

    def clamp_to_reach(self, eye: np.ndarray) -> np.ndarray:
        x, y, _ = self.world.base_pose()
        off = np.asarray(eye[:2]) - (x, y)
        r = float(np.linalg.norm(off))
        reach = float(self.cfg["camera"]["max_reach"])
        if r > reach:
            eye = np.array([x + off[0] * reach / r, y + off[1] * reach / r, eye[2]])
        return np.asarray(eye, float)

    # -- lifting -----------------------------------------------------------------------------
    def lift(self, view: View) -> list[InstanceCloud]:
        """Instance masks of one view -> world-frame point clouds, voxel-downsampled with open3d."""
        out = []
        for det in self.backend.detect(view):
            pts = backproject(view.depth, view.K, view.T_world_cam, det.mask)
            if len(pts) == 0:
                continue
            if self._colours is None:
                from runtime.grounding import ColourTable

                self._colours = ColourTable.load()
            from runtime.grounding import detect_colour

            pc = point_cloud(pts, view.rgb[det.mask & (view.depth > 0) & (view.depth < 50)])
            pc = pc.voxel_down_sample(self.voxel / 2)
            colours = np.asarray(pc.colors)
            out.append(
                InstanceCloud(
                    det.label,
                    np.asarray(pc.points),
                    det.hint,
                    view.name,
                    colours.mean(axis=0) if len(colours) else np.zeros(3),
                    detect_colour(view.rgb, det.mask, self._colours),
                    float(det.score),
                )
            )
        return out
