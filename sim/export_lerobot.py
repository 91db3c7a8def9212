"""Recorded episodes written as LeRobot datasets (codebase v3.0) with lerobot's own API.

An :class:`EpisodeRecorder` sits around ``World.execute`` (the expert of :mod:`sim.missions` calls
it for every step; the runtime can do the same for ``beast missions`` / ``beast chat``) and keeps
one :class:`RecordedFrame` per executed symbolic step: what the robot saw and its state *before*
the step, the control that carried the step out, and the step's symbolic action and status.
:class:`LeRobotWriter` turns :class:`RecordedEpisode` objects into a dataset with
``LeRobotDataset.create`` / ``add_frame`` (the instruction as the ``task``) / ``save_episode`` /
``finalize``.

Features (``H`` = ``camera_size``):

==============================  ============  =========================================================
``observation.images.<cam>``    image/video   RGB of the robot camera, ``(H, H, 3)`` uint8
``observation.depth.<cam>``     image         depth in millimetres as uint16 split over two channels (see below)
``observation.state``           float32 (12)  arm joints 1-7, the two finger joints, base x, y, yaw
``action``                      float32 (12)  PandaOmron's 12-wide action layout (see below)
``symbolic.action`` / ``.object`` / ``.status``   string  the step (``pickup``, ``bread``) and its status
``symbolic.*_index``            int64 (1)     the same as indices into the ontology / ``sim.skills.STATUSES``
``next.done``                   bool (1)      true on the last step of the episode
==============================  ============  =========================================================

Import lerobot (this module's writer does) before the first render in a process: torch loads
triton, whose bundled LLVM segfaults when it is loaded after Mesa's software EGL has rendered.

Depth is stored as a lossless PNG image (always ``image``, also when RGB is video, since a video
codec would corrupt it): channel 0 holds the high byte and channel 1 the low byte of the depth
in millimetres (uint16, 1 mm steps, up to 65.5 m), channel 2 is 0; :func:`decode_depth` turns a
stored frame (uint8 ``HWC`` or lerobot's float ``CHW`` in [0, 1]) back into metres. A float
array feature would get per-pixel statistics from lerobot (megabytes of metadata per episode).

The ``action`` slots follow ``robot._action_split_indexes`` of PandaOmron's HYBRID_MOBILE_BASE
controller (arm OSC 0-5, torso 6, base 7-9, gripper 10) plus its last element, the base-mode
flag. In ``fast`` fidelity nothing is driven by a controller, so the action is what a controller
would have been asked for, derived from the step: the base slots hold the base displacement of
the step in the base frame at its start (forward, left, yaw) divided by ``base_step_seconds``
(m/s, rad/s, not normalised to the controller's [-1, 1]); the arm and torso slots are 0 (the arm
stays in its carry pose); the gripper slot is +1 when the gripper is closed after the step and
-1 when open; the mode flag is +1 when the base moved, else -1.
"""

from __future__ import annotations

import json
import logging
import math
import shutil
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from sim.skills import STATUSES

if TYPE_CHECKING:  # pragma: no cover
    from sim.world import StepResult, World

FORMAT_VERSION = "v3.0"  # the LeRobot codebase version this exporter reads and writes
ARM_NAMES = [f"arm_joint{i}" for i in range(1, 8)]
STATE_NAMES = [*ARM_NAMES, "finger_joint1", "finger_joint2", "base_x", "base_y", "base_yaw"]
PART_NAMES = {
    "right": ["arm_dx", "arm_dy", "arm_dz", "arm_dax", "arm_day", "arm_daz"],
    "torso": ["torso"],
    "base": ["base_vx", "base_vy", "base_wz"],
    "right_gripper": ["gripper"],
}


class ExportError(ValueError):
    """Bad input to the exporter; the message is one line."""


@dataclass
class RecordedFrame:
    rgb: np.ndarray  # (H, W, 3) uint8, before the step
    depth: np.ndarray  # (H, W, 3) uint8, depth in mm (see encode_depth), before the step
    state: np.ndarray  # (12,) float32, before the step
    action: np.ndarray  # (12,) float32, the control of the step
    symbolic_action: str
    symbolic_object: str
    status: str


@dataclass
class RecordedEpisode:
    task: str  # the instruction
    frames: list[RecordedFrame] = field(default_factory=list)
    meta: dict[str, Any] = field(default_factory=dict)


# -- recording ---------------------------------------------------------------------------------
def action_layout(world: World) -> tuple[list[str], dict[str, tuple[int, int]]]:
    """Names of the 12 action slots and the split indexes, read from the robot (not hard-coded)."""
    robot = world.env.robots[0]
    split = {k: (int(a), int(b)) for k, (a, b) in robot._action_split_indexes.items()}
    dim = int(world.env.action_dim)
    names = [f"a{i}" for i in range(dim)]
    for part, (a, b) in split.items():
        sub = PART_NAMES.get(part, [f"{part}_{j}" for j in range(b - a)])
        names[a:b] = sub if len(sub) == b - a else [f"{part}_{j}" for j in range(b - a)]
    for i in range(max(b for _, b in split.values()), dim):
        names[i] = "base_mode"
    return names, split


def encode_depth(depth_m: np.ndarray) -> np.ndarray:
    """Metres ``(H, W)`` -> uint8 ``(H, W, 3)``: millimetres as uint16, high byte, low byte, 0."""
    mm = np.clip(np.rint(np.asarray(depth_m, dtype=np.float64) * 1000.0), 0, 65535).astype(np.uint16)
    out = np.zeros((*mm.shape, 3), dtype=np.uint8)
    out[..., 0], out[..., 1] = mm >> 8, mm & 0xFF
    return out


def decode_depth(image: Any) -> np.ndarray:
    """A stored depth frame (uint8 ``HWC``, or float ``CHW`` in [0, 1] as lerobot returns it) -> metres ``(H, W)``."""
    a = np.asarray(image)
    if a.dtype != np.uint8:  # lerobot's tensors: float CHW scaled by 1/255
        a = np.rint(np.moveaxis(a, 0, -1) * 255.0).astype(np.uint8)
    return ((a[..., 0].astype(np.uint32) << 8) | a[..., 1]).astype(np.float32) / 1000.0


def robot_state(world: World) -> np.ndarray:
    d = world.d
    arm = [d.qpos[a] for a in world._arm_qadr]
    fingers = [d.qpos[a] for a in world._finger_qadr]
    return np.asarray([*arm, *fingers, *world.base_pose()], dtype=np.float32)


class EpisodeRecorder:
    """A :class:`sim.missions.StepRecorder` that keeps one frame per step."""

    def __init__(self, world: World, camera_size: int, camera: str | None = None, base_step_seconds: float = 1.0):
        self.world, self.size, self.camera = world, int(camera_size), camera
        self.base_step_seconds = float(base_step_seconds)
        self.names, self.split = action_layout(world)
        self.frames: list[RecordedFrame] = []
        self._pending: tuple[np.ndarray, np.ndarray, np.ndarray, tuple[float, float, float]] | None = None

    def before_step(self, world: World, action: str, target: str) -> None:
        camera = self.camera or world.cfg["robot"]["camera"]
        frame = world.renderer(self.size).render(world.d, camera, seg=False)
        depth = encode_depth(frame.depth)
        self._pending = (np.ascontiguousarray(frame.rgb, dtype=np.uint8), depth, robot_state(world), world.base_pose())

    def after_step(self, world: World, result: StepResult) -> None:
        from sim.objects import instance_symbol

        assert self._pending is not None, "after_step without before_step"
        rgb, depth, state, (x0, y0, yaw0) = self._pending
        self._pending = None
        x1, y1, yaw1 = world.base_pose()
        c, s = math.cos(yaw0), math.sin(yaw0)
        dx, dy = x1 - x0, y1 - y0
        local = (c * dx + s * dy, -s * dx + c * dy, (yaw1 - yaw0 + math.pi) % (2 * math.pi) - math.pi)
        act = np.zeros(len(self.names), dtype=np.float32)
        a, b = self.split["base"]
        act[a:b] = np.asarray(local[: b - a]) / self.base_step_seconds
        g = self.split.get("right_gripper")
        if g is not None:
            closed = world.d.qpos[world._finger_qadr[0]] < 0.5 * world.cfg["robot"]["gripper_open"]
            act[g[0] : g[1]] = 1.0 if closed else -1.0
        if "base_mode" in self.names:
            act[self.names.index("base_mode")] = 1.0 if np.linalg.norm(local) > 1e-6 else -1.0
        target = result.target
        onto = world.onto
        symbol = target if target in onto.object_index else instance_symbol(target)
        self.frames.append(RecordedFrame(rgb, depth, state, act, result.action, symbol, result.status))

    def take(self, task: str, meta: dict[str, Any] | None = None) -> RecordedEpisode:
        episode = RecordedEpisode(task, self.frames, dict(meta or {}))
        self.frames = []
        return episode


# -- writing ---------------------------------------------------------------------------------
def features_for(camera: str, size: int, action_names: list[str], use_videos: bool) -> dict[str, dict]:
    """The LeRobot feature dict of an export."""
    hwc = ["height", "width", "channels"]
    scalar = {"shape": (1,), "names": None}
    return {
        f"observation.images.{camera}": {
            "dtype": "video" if use_videos else "image",
            "shape": (size, size, 3),
            "names": hwc,
        },
        f"observation.depth.{camera}": {"dtype": "image", "shape": (size, size, 3), "names": hwc},
        "observation.state": {"dtype": "float32", "shape": (len(STATE_NAMES),), "names": STATE_NAMES},
        "action": {"dtype": "float32", "shape": (len(action_names),), "names": action_names},
        "symbolic.action": {"dtype": "string", **scalar},
        "symbolic.object": {"dtype": "string", **scalar},
        "symbolic.status": {"dtype": "string", **scalar},
        "symbolic.action_index": {"dtype": "int64", **scalar},
        "symbolic.object_index": {"dtype": "int64", **scalar},
        "symbolic.status_index": {"dtype": "int64", **scalar},
        "next.done": {"dtype": "bool", **scalar},
    }


def _quiet_lerobot() -> None:
    import datasets

    datasets.disable_progress_bars()
    try:  # libx264 prints a statistics block per encoded episode
        import av

        av.logging.set_level(av.logging.ERROR)
    except (ImportError, AttributeError):
        pass
    for name in ("lerobot", "datasets", "huggingface_hub"):
        logging.getLogger(name).setLevel(logging.ERROR)


class LeRobotWriter:
    """Writes :class:`RecordedEpisode` objects into a new LeRobot dataset at ``root`` (must not exist)."""

    def __init__(
        self,
        root: str | Path,
        repo_id: str,
        features: dict[str, dict],
        fps: int,
        use_videos: bool = False,
        vcodec: str = "h264",
    ):
        from lerobot.datasets.lerobot_dataset import LeRobotDataset

        from sim.ontology import default_ontology

        _quiet_lerobot()
        root = Path(root)
        if root.exists():
            raise ExportError(f"{root} already exists; a LeRobot dataset is written into a new directory")
        self.features, self.root = features, root
        self.onto = default_ontology()
        self.dataset = LeRobotDataset.create(
            repo_id,
            fps=int(fps),
            features=features,
            root=root,
            robot_type="PandaOmron",
            use_videos=use_videos,
            vcodec=vcodec,
        )
        self.image_key = next(k for k in features if k.startswith("observation.images."))
        self.depth_key = next(k for k in features if k.startswith("observation.depth."))
        self.episodes = 0
        self.lengths: list[int] = []

    def _frame_dict(self, f: RecordedFrame, last: bool, task: str) -> dict[str, Any]:
        return {
            self.image_key: f.rgb,
            self.depth_key: f.depth,
            "observation.state": f.state,
            "action": f.action,
            "symbolic.action": f.symbolic_action,
            "symbolic.object": f.symbolic_object,
            "symbolic.status": f.status,
            "symbolic.action_index": np.array([self.onto.action_index.get(f.symbolic_action, -1)], dtype=np.int64),
            "symbolic.object_index": np.array([self.onto.object_index.get(f.symbolic_object, -1)], dtype=np.int64),
            "symbolic.status_index": np.array(
                [STATUSES.index(f.status) if f.status in STATUSES else -1], dtype=np.int64
            ),
            "next.done": np.array([last], dtype=bool),
            "task": task,
        }

    def check(self, episode: RecordedEpisode, label: str) -> None:
        """Shapes and dtypes of every frame against the features, before anything is written."""
        if not episode.frames:
            raise ExportError(f"{label} has no frames; an episode needs at least one recorded step")
        if not isinstance(episode.task, str) or not episode.task.strip():
            raise ExportError(f"{label} has no task (instruction) text")
        for i, f in enumerate(episode.frames):
            for key, value in self._frame_dict(f, False, episode.task).items():
                if key == "task" or self.features[key]["dtype"] == "string":
                    continue
                want = tuple(self.features[key]["shape"])
                got = tuple(np.shape(value))
                if got != want:
                    raise ExportError(f"{label} frame {i}: feature {key} has shape {got}, expected {want}")
                dtype = self.features[key]["dtype"]
                expect = np.uint8 if dtype in ("image", "video") else np.dtype(dtype)
                if np.asarray(value).dtype != expect:
                    raise ExportError(
                        f"{label} frame {i}: feature {key} has dtype {np.asarray(value).dtype}, expected {expect}"
                    )

    def add(self, episode: RecordedEpisode) -> int:
        """Validate, then ``add_frame`` every frame and ``save_episode``; returns the episode index."""
        label = f"episode {self.episodes}" + (
            f" ({episode.meta.get('mission')})" if episode.meta.get("mission") else ""
        )
        self.check(episode, label)
        n = len(episode.frames)
        try:
            for i, f in enumerate(episode.frames):
                self.dataset.add_frame(self._frame_dict(f, i == n - 1, episode.task))
            with warnings.catch_warnings():  # lerobot's stats cast next.done from bool, and say so
                warnings.simplefilter("ignore", RuntimeWarning)
                self.dataset.save_episode()
        except ValueError as e:  # lerobot's own validation: first line only
            self.dataset.clear_episode_buffer()
            raise ExportError(f"{label}: {str(e).strip().splitlines()[-1]}") from None
        self.episodes += 1
        self.lengths.append(n)
        return self.episodes - 1

    def close(self) -> None:
        self.dataset.finalize()


# -- reading and merging -----------------------------------------------------------------------
def format_version(root: str | Path) -> str:
    """The ``codebase_version`` in ``meta/info.json``; ExportError when it is not a LeRobot dataset."""
    info_path = Path(root) / "meta" / "info.json"
    try:
        info = json.loads(info_path.read_text())
    except (OSError, json.JSONDecodeError):
        raise ExportError(f"{root} is not a finished LeRobot dataset (no readable meta/info.json)") from None
    return str(info.get("codebase_version", "unknown"))


def check_format(root: str | Path) -> None:
    version = format_version(root)
    if version != FORMAT_VERSION:
        raise ExportError(
            f"{root} was written by LeRobot format {version}; this exporter reads and writes {FORMAT_VERSION} only "
            "(convert it with lerobot.datasets.v30.convert_dataset_v21_to_v30)"
        )


def load_exported(root: str | Path, repo_id: str, video_backend: str = "pyav"):
    """Open a finished export offline, after checking its format version."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    _quiet_lerobot()
    check_format(root)
    return LeRobotDataset(repo_id, root=str(root), video_backend=video_backend)


def merge_datasets(parts: list[Path], out: Path, repo_id: str) -> None:
    """Join finished datasets (same features) into a new one at ``out`` (must not exist yet)."""
    from lerobot.datasets.aggregate import aggregate_datasets

    _quiet_lerobot()
    if not parts:
        raise ExportError("nothing to merge: no finished chunks")
    for p in parts:
        check_format(p)
    if out.exists():
        shutil.rmtree(out)
    root_logger = logging.getLogger()
    level = root_logger.level
    root_logger.setLevel(logging.WARNING)  # aggregate_datasets logs every phase on the root logger
    try:
        aggregate_datasets(
            repo_ids=[f"{repo_id}-{p.name}" for p in parts], aggr_repo_id=repo_id, roots=parts, aggr_root=out
        )
    except ValueError as e:
        raise ExportError(f"cannot merge the chunks: {str(e).strip().splitlines()[0]}") from None
    finally:
        root_logger.setLevel(level)
