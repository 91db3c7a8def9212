"""What the explorer needs from the world that ``sim`` does not model yet, done as wrappers.

- :class:`RuledWorld` wraps a :class:`sim.world.World`: ``open`` fails with ``TargetInaccessible``
  when a movable object lies in the door's swept volume or the drawer's pull path (ground
  truth from the door/tray geoms, :func:`blockers`), or when the fixture is marked stuck; a
  ``pickup`` of a slippery object fails with ``ObjectNotPickedUp``. The proper ``sim`` change:
  the same check inside ``sim.skills.Open`` (and ``stuck``/``slippery`` flags in the scene spec).
- :func:`place_at`: put the held object down at an exact pose (the paper's "pick back" needs
  it; ``place`` picks a free spot). The proper change: a ``place_at`` skill in ``sim.skills``.
- Interventions made outside the robot (:func:`add_object`, :func:`remove_object`,
  :func:`move_object`) return the instances a person touched, the signal the paper gets from
  watching hands. The proper change: ``World.intervene(...)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from sim import state as st
from sim.objects import instance_symbol

if TYPE_CHECKING:  # pragma: no cover
    from sim.world import StepResult, World


def _object_samples(world: World, obj: str) -> np.ndarray:
    p = st.object_pos(world, obj)
    e = st.object_extent(world, obj)
    ring = [np.zeros(2)] + [
        e.radius * np.array([math.cos(a), math.sin(a)]) for a in np.linspace(0, 2 * math.pi, 8, False)
    ]
    out = []
    for dz in (e.bottom + 0.005, (e.bottom + e.top) / 2, e.top - 0.005):
        for r in ring:
            out.append([p[0] + r[0], p[1] + r[1], p[2] + dz])
    return np.array(out)


def blockers(world: World, fixture: str) -> list[str]:
    """Movable objects that the fixture's door or drawer would hit when opened (ground truth)."""
    fx = world.env.fixtures[fixture]
    m, d = world.m, world.d
    bid = world.env.fixture_body_ids[fixture]
    R = d.xmat[bid].reshape(3, 3)
    normal = R[:, 0]
    out = []
    if "door_hinge" in fx.joint_specs_local:
        if st.is_open(world, fixture):
            return []
        door_body = m.body(fx.name_of("door")).id
        hinge = d.xpos[door_body].copy()
        gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, fx.name_of("door"))
        half = m.geom_size[gid]
        along = d.xmat[door_body].reshape(3, 3)[:, 1]
        width, z0, z1 = 2 * half[1], d.geom_xpos[gid][2] - half[2], d.geom_xpos[gid][2] + half[2]
        angle = abs(fx.joint_specs_local["door_hinge"].open)
        for obj in sorted(world.active):
            if obj == world.held:
                continue
            q = _object_samples(world, obj) - hinge
            a, b = q @ normal, q @ along
            ang = np.arctan2(a, b)
            hit = (a >= 0) & (np.hypot(a, b) <= width) & (ang >= 0) & (ang <= angle) & (q[:, 2] + hinge[2] >= z0)
            hit &= q[:, 2] + hinge[2] <= z1
            if hit.any():
                out.append(obj)
    elif "tray_slide" in fx.joint_specs_local:
        if st.is_open(world, fixture):
            return []
        gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, fx.name_of("tray_front"))
        half = m.geom_size[gid]
        c = d.geom_xpos[gid]
        face = c + normal * half[0]
        travel = fx.joint_specs_local["tray_slide"].open
        lateral = R[:, 1]
        for obj in sorted(world.active):
            if obj == world.held:
                continue
            q = _object_samples(world, obj) - face
            a, b, z = q @ normal, q @ lateral, q[:, 2]
            hit = (a >= 0) & (a <= travel + 0.03) & (np.abs(b) <= half[1]) & (np.abs(z) <= half[2])
            if hit.any():
                out.append(obj)
    return out


@dataclass
class RuledWorld:
    """A world whose ``open`` respects obstructions and stuck fixtures; everything else passes through."""

    world: Any
    stuck: set[str] = field(default_factory=set)
    obstruction: bool = True
    slippery: set[str] = field(default_factory=set)  # objects that slip from the gripper on pickup

    def __getattr__(self, name: str) -> Any:
        return getattr(self.world, name)

    def execute(self, batch: list[tuple[str, Any]]) -> list[StepResult]:
        from sim.world import StepResult

        results: list[StepResult] = []
        for action, target in batch:
            fixture = str(target)
            if action == "open" and fixture in self.world.env.fixtures:
                why = ""
                if fixture in self.stuck:
                    why = f"the {fixture} is stuck and does not open"
                elif self.obstruction:
                    hit = blockers(self.world, fixture)
                    if hit:
                        why = f"the {fixture} is blocked by {', '.join(hit)}"
                if why and self.world.in_reach(fixture):
                    res = StepResult(action, fixture, fixture, "TargetInaccessible", why)
                    res.robot_pose, res.held = self.world.base_pose(), self.world.held
                    res.observation = self.world.observe()
                    results.append(res)
                    return results
            if action == "pickup" and str(target) in self.slippery and self.world.held is None:
                res = StepResult(
                    action, str(target), str(target), "ObjectNotPickedUp", f"the {target} slipped from the gripper"
                )
                res.robot_pose, res.held = self.world.base_pose(), None
                res.observation = self.world.observe()
                return results + [res]
            results += self._exact(action, target) or self.world.execute([(action, target)])
            if not results[-1].success:
                return results
        return results

    def _exact(self, action: str, target: Any) -> list[StepResult]:
        """Act on exactly the instance named, also when its id is a bare symbol (``cup`` next to ``cup_2``).

        ``World.execute`` reads ``cup`` as "the best cup"; the proper sim change is an exact-instance target.
        """
        from sim.skills import Failure
        from sim.world import StepResult

        w = self.world
        if not isinstance(target, str) or target not in w.active or action not in ("pickup", "goto"):
            return []
        if len(w.instances_of(instance_symbol(target))) < 2:
            return []
        skill = w.skills[action]
        try:
            message, _ = skill.run(w, target)
            res = StepResult(action, target, target, "ActionSuccessful", message)
        except Failure as f:
            res = StepResult(action, target, target, f.status, f.message)
        res.robot_pose, res.held = w.base_pose(), w.held
        res.observation = w.observe()
        return [res]


def unwrap(world: Any) -> World:
    while isinstance(world, RuledWorld):
        world = world.world
    return world


# -- primitives the skills lack ----------------------------------------------------------------
def place_at(world: Any, pos: np.ndarray, quat: np.ndarray | None = None) -> bool:
    """Release the held object at an exact pose (a pick-back); False when nothing is held."""
    w = unwrap(world)
    held = w.held
    if held is None:
        return False
    w.skills["place"].motion.release(w, held, np.asarray(pos, float))
    if quat is not None:
        w.set_object_pose(held, np.asarray(pos, float), np.asarray(quat, float))
        w.settle()
    return True


def object_pose(world: Any, obj: str) -> tuple[np.ndarray, np.ndarray]:
    """Where the robot grasped an object (proprioception at grasp time)."""
    w = unwrap(world)
    bid = w.env.movable_body_ids[obj]
    return w.d.xpos[bid].copy(), w.d.xquat[bid].copy()


# -- interventions -------------------------------------------------------------------------------
def add_object(world: Any, obj: str, receptacle: str) -> list[str]:
    """A person puts ``obj`` (an unused pool instance) on/in ``receptacle``; returns what they touched."""
    w = unwrap(world)
    if obj in w.active:
        raise ValueError(f"{obj} is already in the scene")
    if obj not in w.env.movables:
        raise ValueError(f"{obj} is not in the world's object pool")
    w.active.add(obj)
    w._enable(obj, True)
    pos = w.free_spot(receptacle, obj)
    if pos is None:
        w._park(obj, np.array(w.cfg["park"], float))
        w.active.discard(obj)
        raise ValueError(f"no free spot for {obj} in/on {receptacle}")
    w.set_object_pose(obj, pos)
    w.settle()
    return [receptacle, obj]


def remove_object(world: Any, obj: str) -> list[str]:
    """A person takes ``obj`` away; returns where it was (and the object)."""
    w = unwrap(world)
    loc = st.location_of(w, obj)
    w.active.discard(obj)
    w._park(obj, np.array(w.cfg["park"], float) + np.array([0.4 * list(w.env.movables).index(obj), 0, 0]))
    w.settle()
    return ([loc[1]] if loc else []) + [obj]


def move_object(world: Any, obj: str, receptacle: str) -> list[str]:
    """A person moves ``obj`` into/onto ``receptacle``; returns both places and the object."""
    w = unwrap(world)
    loc = st.location_of(w, obj)
    pos = w.free_spot(receptacle, obj)
    if pos is None:
        raise ValueError(f"no free spot for {obj} in/on {receptacle}")
    w.set_object_pose(obj, pos)
    w.settle()
    return ([loc[1]] if loc else []) + [receptacle, obj]
