"""What the explorer needs from the world that ``sim`` does not model yet, done as wrappers.

- :class:`RuledWorld` wraps a :class:`sim.world.World`: ``open`` fails with ``TargetInaccessible``
  when a movable object lies in the door's swept volume or the drawer's pull path (ground
  truth from the door/tray geoms, :func:`blockers`), or when the fixture is marked stuck; a
  ``pickup`` of a slippery object fails with ``ObjectNotPickedUp``. The proper ``sim`` change:
  the same check inside ``sim.skills.Open`` (``sim.skills.Close`` already checks the door's arc
  with ``sim.state.door_blockers``), and ``stuck``/``slippery`` flags in the scene spec.
- :func:`place_at`: put the held object down at an exact pose (the paper's "pick back" needs
  it; ``place`` picks a free spot). The proper change: a ``place_at`` skill in ``sim.skills``.
- Interventions made outside the robot (:func:`add_object`, :func:`remove_object`,
  :func:`move_object`) return the instances a person touched, the signal the paper gets from
  watching hands. The proper change: ``World.intervene(...)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from sim import state as st
from sim.objects import instance_symbol
from sim.skills import Failure

if TYPE_CHECKING:  # pragma: no cover
    from sim.world import StepResult, World


def blockers(world: World, fixture: str) -> list[str]:
    """Movable objects that the fixture's door or drawer would hit when opened (ground truth, ``sim.state``)."""
    return st.door_blockers(world, fixture) + st.drawer_blockers(world, fixture)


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
    try:
        w.skills["place"].motion.release(w, held, np.asarray(pos, float))
    except Failure:
        # the arm cannot reach the exact spot from where the base stands now: put the object back
        # kinematically (restoration is bookkeeping of the explorer, not a skill the user asked for)
        w.skills["place"].motion.let_go(w)
        w.set_object_pose(held, np.asarray(pos, float))
        w.settle()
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
