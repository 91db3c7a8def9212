"""The robosuite environment of the kitchen: ``BeastKitchen``.

Importing this module registers the class with robosuite, so::

    import sim.env
    env = robosuite.make("BeastKitchen", robots="PandaOmron", camera_segmentations="instance",
                         camera_depths=True, camera_names="beast_head")

works with robosuite's usual arguments. The model holds every fixture of the ontology and a
*pool* of movable instances (``conf/scene/default.yaml``: ``pool``). A scene (:mod:`sim.scene`)
only moves fixtures (``model.body_pos``), recolours geoms and places or parks pool objects, so
one compiled model serves every scene over the same pool: building costs seconds, a scene
change milliseconds.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from collections import OrderedDict
from typing import Any

import numpy as np
from robosuite.environments.manipulation.manipulation_env import ManipulationEnv
from robosuite.models.arenas import EmptyArena
from robosuite.models.tasks import ManipulationTask
from robosuite.utils.mjcf_utils import find_elements, new_element
from robosuite.utils.observables import Observable, sensor

from sim.fixtures import Fixture, build_fixture, yaw_facing
from sim.objects import build_movable, instance_names
from sim.scene import load_scene_config

__all__ = ["BeastKitchen"]


def _yaw_quat(yaw: float) -> np.ndarray:
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


class BeastKitchen(ManipulationEnv):
    """A small kitchen room with articulated fixtures, a pool of movable objects and PandaOmron.

    Args:
        robots: robosuite robot name(s); the skills assume ``PandaOmron``.
        layout: ``{fixture: (x, y, yaw)}`` build-time poses (a scene may move fixtures later).
        pool: ``{symbol: count}`` of movable instances to build; defaults to conf ``pool``.
        fixtures: which fixtures to build; defaults to all of conf ``fixtures``.
        scene_config: the parsed ``conf/scene/default.yaml`` (loaded when not given).
        **kwargs: robosuite ``ManipulationEnv`` arguments (cameras, renderers, control_freq, ...).
    """

    def __init__(
        self,
        robots: str | list[str] = "PandaOmron",
        layout: dict[str, tuple[float, float, float]] | None = None,
        pool: dict[str, int] | None = None,
        fixtures: list[str] | None = None,
        scene_config: dict[str, Any] | None = None,
        **kwargs: Any,
    ):
        self.cfg = scene_config or load_scene_config()
        self.fixture_names = list(fixtures or self.cfg["fixtures"])
        self.pool = dict(pool or self.cfg["pool"])
        self.layout = dict(layout or default_layout(self.cfg, self.fixture_names))
        self.fixtures: dict[str, Fixture] = {}
        self.movables: dict[str, Any] = {}
        kwargs.setdefault("camera_names", self.cfg["robot"]["camera"])
        kwargs.setdefault("initialization_noise", None)
        kwargs.setdefault("hard_reset", False)
        kwargs.setdefault("use_camera_obs", False)
        kwargs.setdefault("has_offscreen_renderer", kwargs.get("use_camera_obs", False))
        kwargs.setdefault("has_renderer", False)
        kwargs.setdefault("control_freq", self.cfg["physics"]["control_freq"])
        kwargs.setdefault("render_camera", None)
        kwargs.setdefault("ignore_done", True)
        super().__init__(robots=robots, **kwargs)

    # -- model ---------------------------------------------------------------------------
    def _load_model(self) -> None:
        super()._load_model()
        robot_cfg = self.cfg["robot"]
        x0, y0, yaw0 = robot_cfg["start"]
        self.robots[0].robot_model.set_base_xpos(np.array([x0, y0, 0.0]))
        self.robots[0].robot_model.set_base_ori(np.array([0.0, 0.0, yaw0]))

        arena = EmptyArena()
        for geom in list(arena.worldbody.findall("geom")):
            if geom.get("name", "").startswith("wall_"):
                arena.worldbody.remove(geom)
        room = self.cfg["room"]
        half, wh, wt = room["half_size"], room["wall_height"], room["wall_thickness"]
        for i, (px, py, sx, sy) in enumerate(
            ((half + wt, 0, wt, half), (-half - wt, 0, wt, half), (0, half + wt, half, wt), (0, -half - wt, half, wt))
        ):
            arena.worldbody.append(
                new_element(
                    "geom",
                    name=f"room_wall{i}",
                    type="box",
                    pos=f"{px} {py} {wh / 2}",
                    size=f"{sx} {sy} {wh / 2}",
                    rgba="0.85 0.84 0.8 1",
                    group="1",
                )
            )
        arena.worldbody.append(
            new_element(
                "camera", name="overview", mode="fixed", pos=f"0 {-half * 0.2} {half * 2.6}", quat="0.99 0.1 0 0"
            )
        )
        arena.set_origin([0, 0, 0])

        colours = self.cfg["colours"]
        for name in self.fixture_names:
            rgba = colours[self.cfg["default_colours"].get(name, "gray")]
            fx = build_fixture(name, self.cfg["fixtures"][name], rgba)
            x, y, yaw = self.layout[name]
            fx.get_obj().set("pos", f"{x} {y} 0")
            fx.get_obj().set("quat", " ".join(f"{q:.6f}" for q in _yaw_quat(yaw)))
            self.fixtures[name] = fx
        park = np.array(self.cfg["park"], dtype=float)
        for i, inst in enumerate(instance_names(self.pool)):
            obj = build_movable(inst, self.cfg["objects"])
            obj.get_obj().set("pos", " ".join(str(v) for v in park + np.array([0.3 * i, 0.0, 0.0])))
            self.movables[inst] = obj

        self.model = ManipulationTask(
            mujoco_arena=arena,
            mujoco_robots=[robot.robot_model for robot in self.robots],
            mujoco_objects=list(self.fixtures.values()) + list(self.movables.values()),
        )
        self._add_robot_camera()
        self._add_grasp_welds()
        # several contacts per convex pair: a thin plate on a box (a raised cabinet's floor) sinks
        # into it with the single default contact; the ground plane hid that for floor fixtures
        option = find_elements(self.model.root, tags="option", return_first=True)
        ET.SubElement(option, "flag", multiccd="enable")

    def _add_grasp_welds(self) -> None:
        """Inactive weld equalities hand -> each movable and each door, tray and lever body.

        They change nothing unless switched on: the physics fidelity (:mod:`sim.physics_motion`)
        turns one on as its grasp assist, only after a real two-finger hold, and off before it lets go.
        """
        equality = find_elements(self.model.root, tags="equality", return_first=True)
        if equality is None:
            equality = ET.SubElement(self.model.root, "equality")
        bodies = [o.root_body for o in self.movables.values()]
        for fx in self.fixtures.values():
            for local in ("door", "tray", "lever"):
                if find_elements(fx.get_obj(), tags="body", attribs={"name": fx.name_of(local)}, return_first=True):
                    bodies.append(fx.name_of(local))
        for body in bodies:
            equality.append(
                new_element(
                    "weld",
                    name=f"beast_grasp_{body}",
                    body1="gripper0_right_eef",
                    body2=body,
                    active="false",
                    solref="0.01 1",
                )
            )

    def _add_robot_camera(self) -> None:
        rc = self.cfg["robot"]
        body = find_elements(
            self.model.worldbody, tags="body", attribs={"name": "mobilebase0_support"}, return_first=True
        )
        if body is None:  # another robot: mount the camera on its root body
            body = find_elements(self.model.worldbody, tags="body", return_first=True)
        a = math.radians(rc["camera_pitch_deg"])
        body.append(
            new_element(
                "camera",
                name=rc["camera"],
                mode="fixed",
                pos=" ".join(str(v) for v in rc["camera_pos"]),
                xyaxes=f"0 -1 0 {math.sin(a):.5f} 0 {math.cos(a):.5f}",
                fovy=str(rc["camera_fovy"]),
            )
        )

    # -- references ------------------------------------------------------------------------
    def _setup_references(self) -> None:
        super()._setup_references()
        m = self.sim.model
        self.fixture_body_ids = {n: m.body_name2id(fx.root_body) for n, fx in self.fixtures.items()}
        self.movable_body_ids = {n: m.body_name2id(o.root_body) for n, o in self.movables.items()}
        self.movable_joint = {n: o.joints[0] for n, o in self.movables.items()}

    def _setup_observables(self) -> OrderedDict:
        observables = super()._setup_observables()

        @sensor(modality="object")
        def objects_pos(obs_cache: dict) -> np.ndarray:
            return np.concatenate([self.sim.data.body_xpos[i] for i in self.movable_body_ids.values()])

        observables["objects_pos"] = Observable(name="objects_pos", sensor=objects_pos, sampling_rate=self.control_freq)
        return observables

    def _reset_internal(self) -> None:
        super()._reset_internal()
        # fixtures back to the build layout; movables stay parked until a scene places them
        for name, (x, y, yaw) in self.layout.items():
            bid = self.fixture_body_ids[name]
            self.sim.model.body_pos[bid] = (x, y, 0.0)
            self.sim.model.body_quat[bid] = _yaw_quat(yaw)

    # -- task ------------------------------------------------------------------------------
    def reward(self, action: np.ndarray | None = None) -> float:
        """Sparse: 1 when the mission's goal predicates hold (see ``goal``), else 0."""
        return 1.0 if self._check_success() else 0.0

    #: A mission sets this to a callable over the env that says whether its goal holds.
    goal = None

    def _check_success(self) -> bool:
        return bool(self.goal(self)) if callable(self.goal) else False


def default_layout(cfg: dict[str, Any], fixtures: list[str]) -> dict[str, tuple[float, float, float]]:
    """Fixtures on the conf slots in conf order, fronts towards the room centre."""
    slots = cfg["slots"]
    if len(fixtures) > len(slots):
        raise ValueError(f"{len(fixtures)} fixtures but only {len(slots)} slots in conf/scene")
    return {name: (sx, sy, yaw_facing(sx, sy)) for name, (sx, sy) in zip(fixtures, slots, strict=False)}
