"""The vision dataset: seeded kitchens rendered from the robot's viewpoints, with instance masks.

For each scene seed the robot camera records (every view configurable in conf/render_vision.yaml):

* ``start``: the start pose, then ``look_<k>``: three more quarter turns (the look_around views);
* ``goto:<fixture>``: after ``goto`` to some fixtures (the find behaviour's static viewpoints);
* ``held:<object>``: after picking an object up (the held object in front of the camera);
* ``wrist_scan:<fixture>``, ``wrist_front:<fixture>``: at each of those viewpoints, the explorer's
  virtual wrist camera (RoboEXP's "move wrist camera to [position]") from the same poses as
  runtime/explore's scan and front views (camera block of conf/explore/default.yaml);
* ``inspect:<fixture>``: the wrist camera looking into an open fixture from in front and above;

and each openable fixture starts open with probability ``p_open`` (doors open and closed).

Ground truth per pixel is the world's instance segmentation, plus one ``<fixture>_handle``
instance per door/drawer handle (the world draws handles as geoms of the door body; they are
carved out of the fixture here, so the ``handle`` part class is available to exploration).

On disk (one directory, written atomically)::

    index.json                 classes, splits (by scene), frames: file, scene, split, view, instances
    summary.json               instances per class and split, frames per split and view
    frames/s<seed>_<k>.png     RGB
    frames/s<seed>_<k>.npz     instance (int16, indices into the frame's instance_ids, -1 none),
                               depth (float16, metres), K, T_world_cam
"""

from __future__ import annotations

import json
import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sim.files import atomic_directory, atomic_write_json
from train.vision.classes import HANDLE, class_of, vision_classes

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

SPLITS = ("train", "val", "test")
INDEX = "index.json"


class VisionDatasetError(ValueError):
    """A missing or malformed vision dataset; the message names the command that rebuilds it."""


@dataclass
class RenderSettings:
    image_size: int = 128
    goto_views: int = 4  # fixtures visited per scene (random, seeded)
    look_around: bool = True
    held_views: int = 1  # objects picked up per scene, one frame each
    p_open: float = 0.5  # chance each openable fixture starts open
    min_pixels: int = 4  # an instance smaller than this is not listed (it stays in the map)
    handle: bool = True
    wrist_views: bool = True  # the explorer's wrist scan and front views at every goto viewpoint
    inspect_views: int = 2  # open fixtures per scene looked into with the wrist camera


EXPLORE_CONFIG = Path(__file__).resolve().parents[2] / "conf" / "explore" / "default.yaml"


def wrist_camera_config(path: str | Path | None = None) -> dict[str, Any]:
    """The explorer's wrist-camera block (conf/explore/default.yaml ``camera``): one source of truth."""
    import yaml

    return dict(yaml.safe_load(Path(path or EXPLORE_CONFIG).read_text())["camera"])


@dataclass
class VisionFrame:
    """One rendered frame with its ground truth (loaded from disk)."""

    rgb: np.ndarray  # (H, W, 3) uint8
    instance: np.ndarray  # (H, W) int, indices into instance_ids, -1 none
    instance_ids: list[str]
    classes: dict[str, str]  # instance id -> class, for every listed instance
    depth: np.ndarray | None = None
    K: np.ndarray | None = None
    T_world_cam: np.ndarray | None = None
    scene: int = -1
    view: str = ""
    colours: dict[str, str] = field(default_factory=dict)  # instance id -> known colour

    def mask_of(self, instance: str) -> np.ndarray:
        return self.instance == self.instance_ids.index(instance)


def split_scenes(seeds: list[int], fractions: dict[str, float], seed: int = 0) -> dict[str, list[int]]:
    """Assign whole scenes to splits (no scene in two splits); every split with a share gets one if possible."""
    rng = np.random.default_rng(seed)
    order = [int(s) for s in rng.permutation(np.asarray(seeds, dtype=np.int64))]
    names = [s for s in SPLITS if fractions.get(s, 0.0) > 0]
    total = sum(fractions[s] for s in names)
    base = 1 if len(order) >= len(names) else 0  # one scene at least for each requested split
    rest = len(order) - base * len(names)
    counts = {s: base + int(math.floor(rest * fractions[s] / total)) for s in names}
    counts[names[0]] += len(order) - sum(counts.values())
    out, i = {}, 0
    for s in names:
        out[s] = sorted(order[i : i + counts[s]])
        i += counts[s]
    return out


class FrameRecorder:
    """Renders frames with the world's instance map, handles carved out as their own instances."""

    def __init__(self, world: Any, settings: RenderSettings):
        self.world, self.s = world, settings
        self.classes = vision_classes(world.onto, handle=settings.handle)
        m = world.m
        self.instance_ids = list(world.instance_ids)
        self.geom_instance = world.geom_instance.copy()
        if settings.handle:
            fixture_of = {i: n for i, n in enumerate(world.instance_ids) if n in world.env.fixtures}
            for g in range(m.ngeom):
                name = m.geom(g).name
                fx = fixture_of.get(int(world.geom_instance[g]))
                if fx is not None and name.endswith(("handle", "handle_visual")):
                    inst = f"{fx}_{HANDLE}"
                    if inst not in self.instance_ids:
                        self.instance_ids.append(inst)
                    self.geom_instance[g] = self.instance_ids.index(inst)

        self.camera = wrist_camera_config()
        self._wrist = None

    def _wrist_renderer(self):
        from sim.camera import CameraRenderer, robot_geom_ids

        m = self.world.m
        if self._wrist is None or self._wrist[0] is not m:
            size = self.s.image_size
            self._wrist = (m, CameraRenderer(m, size, size), robot_geom_ids(m))
        return self._wrist

    def wrist_pose(self, kind: str) -> tuple[np.ndarray, np.ndarray]:
        """Eye and target of the explorer's ``scan`` or ``front`` view from the current base pose."""
        c = self.camera
        x, y, yaw = self.world.base_pose()
        ahead = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        base = np.array([x, y, 0.0])
        eye = base + ahead * c[f"{kind}_forward"] + np.array([0, 0, c[f"{kind}_height"]])
        target = base + ahead * c[f"{kind}_look_ahead"] + np.array([0, 0, c[f"{kind}_look_height"]])
        return eye, target

    def inspect_pose(self, fixture: str) -> tuple[np.ndarray, np.ndarray] | None:
        """Eye and target looking into ``fixture`` from in front and above (None: no inside region)."""
        from sim.state import fixture_region

        region = fixture_region(self.world, fixture)
        if region is None:
            return None
        c = self.camera
        x, y, yaw = self.world.base_pose()
        ahead = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        target = region.centre.copy()
        eye = target - ahead * c["inspect_distance"] + np.array([0, 0, c["inspect_above"]])
        flat = eye[:2] - np.array([x, y])  # within the arm's reach of the base, as the explorer clamps it
        reach = float(np.linalg.norm(flat))
        if reach > c["max_reach"]:
            eye[:2] = np.array([x, y]) + flat * (c["max_reach"] / reach)
        return eye, target

    def close(self) -> None:
        """Free the wrist camera's GL context now, not in garbage collection after EGL has shut down."""
        if self._wrist is not None:
            self._wrist[1].close()
            self._wrist = None

    def record_wrist(self, eye: np.ndarray, target: np.ndarray, view: str) -> dict[str, Any]:
        """A wrist-camera frame from ``eye`` looking at ``target`` (the robot itself hidden)."""
        from sim.camera import render_look_at

        m, r, robot = self._wrist_renderer()
        fr = render_look_at(r.renderer, m, self.world.d, eye, target, float(self.camera["fovy"]), r.option, robot)
        return self._frame(fr, view)

    def has_handles(self) -> bool:
        return any(i.endswith("_" + HANDLE) for i in self.instance_ids)

    def record(self, view: str) -> dict[str, Any]:
        """A frame of the robot's head camera."""
        return self._frame(self.world.render(size=self.s.image_size), view)

    def _frame(self, frame: Any, view: str) -> dict[str, Any]:
        w = self.world
        inst = np.where(frame.geom_ids >= 0, self.geom_instance[np.maximum(frame.geom_ids, 0)], -1).astype(np.int16)
        counts = np.bincount(inst[inst >= 0].ravel(), minlength=len(self.instance_ids))
        listed = []
        for i in np.nonzero(counts >= self.s.min_pixels)[0]:
            iid = self.instance_ids[i]
            if iid in w.env.movables and iid not in w.active:
                continue
            cls = class_of(iid, self.classes)
            if cls is not None:
                listed.append({"id": iid, "class": cls, "pixels": int(counts[i])})
        colours = {}
        for name, f in w.spec.fixtures.items():
            if f.colour is not None:
                colours[name] = f.colour
        for o in w.spec.objects:
            if o.colour is not None:
                colours[o.id] = o.colour
        colours.update(getattr(w, "spec_colour", {}))
        return {
            "rgb": frame.rgb,
            "instance": inst,
            "depth": frame.depth.astype(np.float16),
            "K": frame.K.astype(np.float32),
            "T_world_cam": frame.T_world_cam.astype(np.float32),
            "view": view,
            "instances": listed,
            "held": w.held,
            "colours": {k: v for k, v in colours.items() if any(e["id"] == k for e in listed)},
        }


def scene_frames(world: Any, recorder: FrameRecorder, seed: int) -> list[dict[str, Any]]:
    """Every configured view of scene ``seed`` (the world is reset to it first)."""
    s = recorder.s
    rng = np.random.default_rng([seed, 7])
    spec = _sample_spec(world, seed)
    for name, f in spec.fixtures.items():
        if name in world.onto.group("openable") and rng.random() < s.p_open:
            f.open = True
    world.reset(spec)
    frames = [recorder.record("start")]
    if s.look_around:
        for k in range(1, 4):
            if world.execute([("rotate", "left_90")])[-1].success:
                frames.append(recorder.record(f"look_{k}"))
        world.reset(spec)
    # the fixtures that hold the scene's objects first (objects in view), then others
    supports = sorted({spec.support_of(o.id) for o in spec.objects} & set(world.env.fixtures))
    others = [str(f) for f in rng.permutation(sorted(set(world.env.fixtures) - set(supports)))]
    inspect = [str(f) for f in rng.permutation(sorted(f for f, x in spec.fixtures.items() if x.open))]
    for fx in ([str(f) for f in rng.permutation(supports)] + others)[: s.goto_views]:
        if world.execute([("goto", str(fx))])[-1].success:
            frames.append(recorder.record(f"goto:{fx}"))
            if s.wrist_views:
                for kind in ("scan", "front"):
                    frames.append(recorder.record_wrist(*recorder.wrist_pose(kind), f"wrist_{kind}:{fx}"))
    for fx in inspect[: s.inspect_views]:
        if world.execute([("goto", fx)])[-1].success and (pose := recorder.inspect_pose(fx)) is not None:
            frames.append(recorder.record_wrist(*pose, f"inspect:{fx}"))
    held = 0
    for obj in rng.permutation(sorted(world.active)):
        if held >= s.held_views:
            break
        world.reset(spec)
        out = world.execute([("goto", str(obj)), ("pickup", str(obj))])
        if out[-1].success:
            frames.append(recorder.record(f"held:{obj}"))
            held += 1
    return frames


def _sample_spec(world: Any, seed: int):
    world.reset(int(seed))  # the world's own seeded draw (with its deterministic redraws)
    import copy

    return copy.deepcopy(world.spec)


def render_dataset(
    out_dir: str | Path,
    seeds: list[int],
    settings: RenderSettings | None = None,
    fractions: dict[str, float] | None = None,
    split_seed: int = 0,
    progress: bool = True,
) -> dict[str, Any]:
    """Render every scene, split by scene, write the dataset atomically; returns the summary."""
    from sim.world import World

    settings = settings or RenderSettings()
    fractions = fractions or {"train": 0.8, "val": 0.1, "test": 0.1}
    if not seeds:
        raise VisionDatasetError("no scene seeds to render: give at least one")
    t0 = time.perf_counter()
    splits = split_scenes(list(seeds), fractions, split_seed)
    split_of = {sd: name for name, ss in splits.items() for sd in ss}
    world = World(seed=int(seeds[0]), camera_size=settings.image_size)
    recorder = FrameRecorder(world, settings)
    entries: list[dict[str, Any]] = []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(seeds), desc="render scenes", unit="scene")
    import cv2

    with atomic_directory(out_dir) as tmp:
        (tmp / "frames").mkdir()
        for sd in seeds:
            try:
                scene = scene_frames(world, recorder, int(sd))
            except BaseException:
                recorder.close()
                raise
            for k, fr in enumerate(scene):
                stem = f"s{int(sd):05d}_{k:02d}"
                cv2.imwrite(str(tmp / "frames" / f"{stem}.png"), fr["rgb"][:, :, ::-1])
                np.savez_compressed(
                    tmp / "frames" / f"{stem}.npz",
                    instance=fr["instance"],
                    depth=fr["depth"],
                    K=fr["K"],
                    T_world_cam=fr["T_world_cam"],
                )
                entries.append(
                    {
                        "stem": f"frames/{stem}",
                        "scene": int(sd),
                        "split": split_of[int(sd)],
                        "view": fr["view"],
                        "held": fr["held"],
                        "instances": fr["instances"],
                        "colours": fr["colours"],
                    }
                )
            if bar is not None:
                bar.update(1)
        if bar is not None:
            bar.close()
        recorder.close()
        index = {
            "format": 1,
            "classes": recorder.classes,
            "instance_ids": recorder.instance_ids,
            "image_size": settings.image_size,
            "handles": recorder.has_handles(),
            "splits": splits,
            "settings": settings.__dict__,
            "frames": entries,
        }
        summary = summarise(index)
        summary["seconds"] = round(time.perf_counter() - t0, 2)
        atomic_write_json(tmp / INDEX, index)
        atomic_write_json(tmp / "summary.json", summary)
    return summary


def summarise(index: dict[str, Any]) -> dict[str, Any]:
    per_class: dict[str, dict[str, int]] = {c: dict.fromkeys(SPLITS, 0) for c in index["classes"]}
    frames = dict.fromkeys(SPLITS, 0)
    views: dict[str, int] = {}
    for e in index["frames"]:
        frames[e["split"]] += 1
        kind = e["view"].split(":")[0]
        views[kind] = views.get(kind, 0) + 1
        for inst in e["instances"]:
            per_class[inst["class"]][e["split"]] += 1
    return {
        "scenes": {s: len(v) for s, v in index["splits"].items()},
        "frames": frames,
        "views": views,
        "instances_per_class": per_class,
        "handles": index["handles"],
    }


def summary_table(summary: dict[str, Any]) -> str:
    lines = ["| class | train | val | test |", "|---|---:|---:|---:|"]
    for c, n in summary["instances_per_class"].items():
        lines.append(f"| {c} | {n['train']} | {n['val']} | {n['test']} |")
    f = summary["frames"]
    lines.append(f"| **frames** | {f['train']} | {f['val']} | {f['test']} |")
    return "\n".join(lines)


# -- reading ------------------------------------------------------------------------------------
REBUILD = "render it with `beast-render-vision out_dir=DIR`"


def load_index(root: str | Path) -> dict[str, Any]:
    p = Path(root) / INDEX
    if not p.is_file():
        raise VisionDatasetError(f"no vision dataset at {root} (missing {INDEX}): {REBUILD}")
    try:
        index = json.loads(p.read_text())
        index["frames"], index["classes"]  # noqa: B018
    except (json.JSONDecodeError, KeyError, TypeError) as e:
        raise VisionDatasetError(f"{p} is corrupt ({e.__class__.__name__}): {REBUILD}") from e
    return index


def load_frame(root: str | Path, entry: dict[str, Any], instance_ids: list[str]) -> VisionFrame:
    import cv2

    root = Path(root)
    rgb = cv2.imread(str(root / f"{entry['stem']}.png"), cv2.IMREAD_COLOR)
    if rgb is None:
        raise VisionDatasetError(f"{root / entry['stem']}.png is missing or unreadable: {REBUILD}")
    with np.load(root / f"{entry['stem']}.npz") as z:
        inst, depth, K, T = z["instance"], z["depth"].astype(np.float32), z["K"], z["T_world_cam"]
    return VisionFrame(
        rgb=np.ascontiguousarray(rgb[:, :, ::-1]),
        instance=inst.astype(np.int32),
        instance_ids=instance_ids,
        classes={i["id"]: i["class"] for i in entry["instances"]},
        depth=depth,
        K=K.astype(np.float64),
        T_world_cam=T.astype(np.float64),
        scene=int(entry["scene"]),
        view=str(entry["view"]),
        colours=dict(entry.get("colours", {})),
    )


def load_split(root: str | Path, split: str, limit: int = 0) -> tuple[list[VisionFrame], list[str]]:
    """The frames of one split (the first ``limit`` when > 0) and the dataset's class list."""
    index = load_index(root)
    if split not in index["splits"]:
        raise VisionDatasetError(f"split {split!r} not in the dataset at {root}; it has {sorted(index['splits'])}")
    entries = [e for e in index["frames"] if e["split"] == split]
    if limit > 0:
        entries = entries[:limit]
    return [load_frame(root, e, index["instance_ids"]) for e in entries], list(index["classes"])
