"""One skill per ontology action, behind a fidelity switch.

A :class:`Skill` owns what does not depend on fidelity: resolving the target, the
affordance check and every precondition that produces an Arena status (each status is raised
by its real cause, see :data:`STATUSES`). The motion itself goes through a :class:`Motion`
backend, which is what a fidelity is:

- ``fast`` (:class:`FastMotion`): the base is teleported through its joints; the arm is posed
  kinematically by damped-least-squares IK (:mod:`sim.arm`) on the point each skill touches
  (the object's grasp point, the spot above the placement, the handle followed along the door
  arc or drawer slide, the button, lever or switch, a point over a pour/fill/clean target),
  with the base allowed to roll along its heading where the arm alone falls short, then
  returned to the carry pose; a grasped object follows the grip site (its collisions off);
  doors and drawers are driven through their joints; each skill ends with a short physics
  settle with the robot pinned in the carry pose. A reach that ends farther than
  ``robot.ik.tolerance`` from its target is ``TargetOutOfRange`` and changes nothing. The
  reaches of the last action are in ``World.reach_trace``; ``World.arm_observer`` sees each pose.
- ``physics`` (:class:`sim.physics_motion.PhysicsMotion`): the robosuite controllers (base
  velocity, OSC arm, torso, gripper) drive the robot through physics to the same targets, with
  the same statuses for the same causes; see that module for how, and docs/BENCHMARKS.md for how
  often each skill succeeds.

Closing a door first checks its swept arc (:func:`sim.state.door_blockers`): an object in the
way gives ``TargetInaccessible`` ("something is blocking the cabinet door").

``skills_for(fidelity)`` returns ``{action: Skill}``; a skill is called as
``skill(world, target) -> (status, resolved_instance, message, observation_or_None)``.
"""

from __future__ import annotations

import importlib
import math
from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from sim import state as st
from sim.arm import Reach
from sim.objects import device_of, instance_symbol

if TYPE_CHECKING:  # pragma: no cover
    from sim.world import World

STATUSES = (
    "ActionSuccessful",
    "TargetOutOfRange",
    "ObjectUnpowered",
    "AlreadyHoldingObject",
    "ObjectNotPickedUp",
    "ReceptacleIsClosed",
    "ReceptacleIsFull",
    "UnsupportedNavigation",
    "TargetInaccessible",
    "InvalidCommand",
    "UnsupportedAction",
)
OK = "ActionSuccessful"
SLIPPED = "slipped"  # in every ObjectNotPickedUp message of a grasp that did not hold (another try may)
ROTATIONS = {"left_45": 45.0, "left_90": 90.0, "right_45": -45.0, "right_90": -90.0, "around": 180.0}


class Failure(Exception):
    """A precondition that failed: the status and a one-line reason."""

    def __init__(self, status: str, message: str, resolved: str | None = None):
        assert status in STATUSES, status
        super().__init__(message)
        self.status, self.message = status, message
        self.resolved = resolved  # the instance a mask resolved to, when the action is refused for it


# -- motion backends -------------------------------------------------------------------------
DOWN = np.array([0.0, 0.0, -1.0])  # the gripper's approach axis onto a surface


def facing(world: World) -> np.ndarray:
    """The approach axis into something in front of the robot (a handle, a button): its heading."""
    _, _, yaw = world.base_pose()
    return np.array([math.cos(yaw), math.sin(yaw), 0.0])


class Motion(ABC):
    """How a fidelity moves the robot and the world; skills call only these.

    Every method that touches something takes the point or site it touches, so a backend can
    send the gripper there; one that cannot reach it raises ``Failure("TargetOutOfRange")``
    and leaves the world as it was.
    """

    def reset(self, world: World) -> None:  # noqa: B027  (a hook: most backends keep no state)
        """The world was just reset to a scene: forget what the last episode left behind."""

    @abstractmethod
    def drive_to(self, world: World, pose: tuple[float, float, float], target: str | None = None) -> None:
        """Drive the base to ``pose`` (``target``: what a goto there is for)."""

    def let_go(self, world: World) -> None:
        """Open the hand where it is and hold nothing (the arm does not move): before a held thing is
        put somewhere kinematically, so that nothing of the grasp keeps it in the hand."""
        held, world.held = world.held, None
        if held is not None:
            world._enable(held, True)
        world.set_gripper(closed=False)

    def stand_clear(
        self, world: World, pose: tuple[float, float, float], target: str | None = None
    ) -> tuple[float, float, float]:
        """Where to stand for a destination ``pose`` (``goto`` ``target``, a viewpoint): ``pose`` itself
        here; in physics the nearest pose clear of open door leaves, so that arriving does not push a
        door shut (for an object, one the arm reaches it from)."""
        return pose

    @abstractmethod
    def grasp(self, world: World, obj: str) -> None: ...

    @abstractmethod
    def can_release(self, world: World, obj: str, pos: np.ndarray) -> bool:
        """Whether ``release(world, obj, pos)`` would reach ``pos`` (lets ``place`` pick a reachable spot)."""

    @abstractmethod
    def release(self, world: World, obj: str, pos: np.ndarray) -> None: ...

    def spot_preference(self, world: World, target: str | None = None) -> np.ndarray | None:
        """A world xy that ``place`` takes the free spot on/in ``target`` nearest to (None: the receptacle's centre
        first, then seeded random spots, as in ``fast``, where the arm reaches every spot alike)."""
        return None

    @abstractmethod
    def actuate(self, world: World, joint: str, value: float, site: str) -> None:
        """Drive ``joint`` to ``value`` with the gripper on ``site`` (a handle, the lever's tip)."""

    @abstractmethod
    def press(self, world: World, joint: str, travel: float, site: str) -> None: ...

    @abstractmethod
    def reach(
        self, world: World, point: np.ndarray, label: str, axis: np.ndarray | None = None, fixture: str | None = None
    ) -> None:
        """Send the gripper to ``point`` and back (a switch, a reach over a sink or a bowl); ``fixture``:
        the switch's, for a stance in front of it where the base stands out of reach."""


class FastMotion(Motion):
    """Kinematic poses plus a short physics settle after each skill.

    The base is teleported through its joints. A reach solves :class:`sim.arm.ArmIK` for the
    torso, the arm and a roll of the base along its heading (within the free space around it),
    poses the robot there kinematically, then returns the base, the torso and the arm to the
    carry pose; the settle runs with the robot pinned in that pose (``World.hold_robot``), never
    with the arm out among the objects. A grasped object follows the grip site (its collisions
    off); doors and drawers are driven through their joints while the gripper follows the
    handle over a few waypoints, as far as it can reach.
    """

    def drive_to(self, world: World, pose: tuple[float, float, float], target: str | None = None) -> None:
        world.set_base_pose(*pose)
        world.settle()

    # reaching ----------------------------------------------------------------------------------
    def _solve(self, world: World, point: np.ndarray, axis: np.ndarray | None, label: str) -> Reach:
        """Pose the robot for ``point``; the pose is kept (and recorded) only if it is reached."""
        q0 = world.d.qpos[world._robot_qadr].copy()
        r = world.arm.solve(point, axis, roll=world.base_roll_range(), label=label)
        world.reach_trace.append(r)
        if r.ok(world.arm.tolerance):
            world.hold_robot()
            if world.arm_observer is not None:
                world.arm_observer(world, r)
        else:
            world.d.qpos[world._robot_qadr] = q0
            mujoco.mj_kinematics(world.m, world.d)
        return r

    def _strict(self, world: World, point: np.ndarray, axis: np.ndarray | None, label: str) -> Reach:
        home = world.base_pose()
        r = self._solve(world, point, axis, label)
        if not r.ok(world.arm.tolerance):
            self._home(world, home)
            raise Failure("TargetOutOfRange", f"the arm cannot reach {label} ({r.residual:.2f} m short)")
        return r

    @staticmethod
    def _home(world: World, pose: tuple[float, float, float]) -> None:
        world.set_base_pose(*pose)
        world.carry_arm()

    @staticmethod
    def _grip_for(world: World, obj: str, pos: np.ndarray) -> np.ndarray:
        """Where the grip site must be for the held ``obj`` to sit at ``pos`` (``World._carry_pose`` inverted)."""
        return (
            pos - np.asarray(world.cfg["robot"]["carry_offset"]) - np.array([0, 0, st.object_extent(world, obj).bottom])
        )

    def reach(
        self, world: World, point: np.ndarray, label: str, axis: np.ndarray | None = None, fixture: str | None = None
    ) -> None:
        home = world.base_pose()
        self._strict(world, point, axis, label)
        self._home(world, home)

    # grasping ----------------------------------------------------------------------------------
    def grasp(self, world: World, obj: str) -> None:
        home = world.base_pose()
        world.set_gripper(closed=False)
        centre = st.object_pos(world, obj)
        if not self._solve(world, centre, DOWN, obj).ok(world.arm.tolerance):
            # a long or wide object is taken by its end or rim nearest the robot
            toward = np.array([home[0], home[1], centre[2]]) - centre
            toward *= 0.6 * st.object_extent(world, obj).radius / max(float(np.linalg.norm(toward)), 1e-6)
            self._strict(world, centre + toward, DOWN, obj)
        world.held = obj
        world._enable(obj, True)
        for g in world.contact_geoms[obj]:  # carried objects pass through the world
            world.m.geom_contype[g] = world.m.geom_conaffinity[g] = 0
        world.set_gripper(closed=True)
        self._home(world, home)
        world.settle()

    def _release_points(self, world: World, obj: str, pos: np.ndarray) -> list[np.ndarray]:
        """Where the gripper may let go: just above the spot, else (an open bin) from the region's top."""
        lift = float(world.cfg["robot"]["ik"]["place_lift"])
        out = [self._grip_for(world, obj, pos + np.array([0.0, 0.0, lift]))]
        for name in world.env.fixtures:
            reg = st.fixture_region(world, name)
            if name not in st.CONTAINERS and reg is not None and reg.contains(pos, margin=0.01):
                top = pos.copy()
                top[2] = max(pos[2] + lift, reg.centre[2] + reg.half[2])
                out.append(self._grip_for(world, obj, top))
        return out

    def can_release(self, world: World, obj: str, pos: np.ndarray) -> bool:
        q0 = world.d.qpos[world._robot_qadr].copy()
        roll = world.base_roll_range()
        ok = False
        for point in self._release_points(world, obj, pos):
            ok = world.arm.solve(point, DOWN, roll=roll).ok(world.arm.tolerance)
            world.d.qpos[world._robot_qadr] = q0
            if ok:
                break
        mujoco.mj_kinematics(world.m, world.d)
        return ok

    def release(self, world: World, obj: str, pos: np.ndarray) -> None:
        home = world.base_pose()
        points = self._release_points(world, obj, pos)
        for i, point in enumerate(points):
            if i == len(points) - 1:
                self._strict(world, point, DOWN, f"the spot for {obj}")
            elif self._solve(world, point, DOWN, f"the spot for {obj}").ok(world.arm.tolerance):
                break
        self.let_go(world)
        world.set_object_pose(obj, pos, np.array([math.cos(home[2] / 2), 0.0, 0.0, math.sin(home[2] / 2)]))
        self._home(world, home)
        world.settle()

    # articulations -----------------------------------------------------------------------------
    def actuate(self, world: World, joint: str, value: float, site: str) -> None:
        """Follow ``site`` from the joint's value now to ``value``: the gripper holds it wherever it reaches."""
        m, d = world.m, world.d
        home = world.base_pose()
        start = float(d.joint(joint).qpos[0])
        sid = m.site(site).id
        n = int(world.cfg["robot"]["ik"]["follow_waypoints"])
        held = []
        for k, v in enumerate(np.linspace(start, value, n + 1)):
            world.set_joint(joint, float(v), pin=False)
            mujoco.mj_kinematics(m, d)
            if any(held) and not held[-1]:  # let go once the handle has left the reach
                break
            r = self._solve(world, d.site_xpos[sid].copy(), facing(world), f"{site} ({k}/{n})")
            held.append(r.ok(world.arm.tolerance))
        if not any(held):
            world.set_joint(joint, start)
            self._home(world, home)
            raise Failure("TargetOutOfRange", f"the arm cannot reach {site} along its path")
        world.set_joint(joint, start, pin=False)
        mujoco.mj_kinematics(m, d)
        self._drive_joint(world, joint, value)
        self._home(world, home)
        world.settle()

    @staticmethod
    def _drive_joint(world: World, joint: str, value: float) -> None:
        tray = world.m.joint(joint).bodyid
        riders = []
        if world.m.jnt_type[world.m.joint(joint).id] == mujoco.mjtJoint.mjJNT_SLIDE:
            fixture = next((n for n, fx in world.env.fixtures.items() if joint.startswith(fx.naming_prefix)), None)
            riders = st.contents(world, fixture) if fixture else []
        before = world.d.xpos[tray].copy()
        world.set_joint(joint, value)
        mujoco.mj_kinematics(world.m, world.d)
        delta = world.d.xpos[tray] - before
        for obj in riders:  # what lies in a drawer slides with it
            world.set_object_pose(
                obj, st.object_pos(world, obj) + delta, world.d.xquat[world.env.movable_body_ids[obj]]
            )

    def press(self, world: World, joint: str, travel: float, site: str) -> None:
        home = world.base_pose()
        self._strict(world, world.d.site(site).xpos.copy(), facing(world), site)
        self._home(world, home)
        world.set_joint(joint, travel)
        world.settle(world.cfg["physics"]["settle_steps"] // 3)
        world.release_joint(joint)
        world.set_joint(joint, 0.0, pin=False)
        world.settle()


# -- skills ----------------------------------------------------------------------------------
class Skill(ABC):
    """Target resolution and preconditions, shared by every fidelity; motion via ``self.motion``."""

    action: str = ""
    needs_object = True  # False: the action takes ``none`` as "no object" (look_around, unsure)

    def __init__(self, motion: Motion):
        self.motion = motion

    def __call__(self, world: World, target: Any) -> tuple[str, str | None, str, Any]:
        resolved: str | None = None
        try:
            resolved = self.resolve(world, target)
            message, obs = self.run(world, resolved)
            return OK, resolved, message, obs
        except Failure as f:
            return f.status, resolved or f.resolved, f.message, None

    # target handling ---------------------------------------------------------------------
    def resolve(self, world: World, target: Any) -> str:
        onto = world.onto
        if isinstance(target, np.ndarray):
            inst = world.resolve_mask(target)
            if inst is None:
                raise Failure("TargetInaccessible", "the mask covers no object the robot can see")
            inst = device_of(inst)
            symbol = instance_symbol(inst)
            if not onto.is_afforded(self.action, symbol):  # the metadata still says what the mask was
                raise Failure("InvalidCommand", f"{self.action} is not afforded by {symbol}", resolved=inst)
            return inst
        target = str(target)
        symbol = target if target in onto.object_index else instance_symbol(target)
        if symbol not in onto.object_index:
            raise Failure("InvalidCommand", f"unknown object {target!r}")
        if not onto.is_afforded(self.action, symbol):
            raise Failure("InvalidCommand", f"{self.action} is not afforded by {symbol}", resolved=target)
        if symbol in onto.kinds["direction"] or symbol in ("none", "previous"):
            return self.resolve_special(world, symbol)
        if target != symbol:  # an exact instance id: cup_2, button_red
            if target not in world.instances_of(symbol):
                raise Failure("TargetInaccessible", f"there is no {target} in this scene")
            return target
        candidates = world.instances_of(symbol)
        if not candidates:
            raise Failure("TargetInaccessible", f"there is no {symbol} in this scene")

        def rank(inst: str) -> tuple:
            return (
                inst == world.held,
                not world.is_accessible(inst),
                not world.in_reach(inst),
                world.distance_to(inst),
            )

        return min(candidates, key=rank)

    def resolve_special(self, world: World, symbol: str) -> str:
        if symbol != "none" or not self.needs_object:
            return symbol
        cands = [c for c in self.none_candidates(world) if world.in_reach(c)]
        if not cands:
            raise Failure("TargetInaccessible", f"{self.action} none: nothing in reach to act on")
        return min(cands, key=world.distance_to)

    def none_candidates(self, world: World) -> list[str]:
        return []

    # shared preconditions ------------------------------------------------------------------
    @staticmethod
    def need_reach(world: World, inst: str) -> None:
        if not world.in_reach(inst):
            raise Failure(
                "TargetOutOfRange",
                f"{inst} is {world.distance_to(inst):.2f} m away (reach {world.cfg['robot']['reach']} m)",
            )

    @staticmethod
    def need_held(world: World) -> str:
        if world.held is None:
            raise Failure("ObjectNotPickedUp", "the robot is not holding anything")
        return world.held

    @staticmethod
    def container_of(world: World, obj: str) -> str | None:
        loc = st.location_of(world, obj)
        return loc[1] if loc is not None else None

    @abstractmethod
    def run(self, world: World, target: str) -> tuple[str, Any]: ...


class Goto(Skill):
    action = "goto"

    def run(self, world: World, target: str) -> tuple[str, Any]:
        here = world.base_pose()
        if target == "previous":
            if world.previous is None:
                raise Failure("UnsupportedNavigation", "there is no previous place to go back to")
            pose = world.previous
        else:
            if target == world.held:
                return f"already at {target} (held)", None
            pose = world.approach_pose(target)
        hit = world.base_collides(*pose)
        if hit == "wall":
            raise Failure("UnsupportedNavigation", f"the way to {target} leaves the room")
        world.previous = here
        self.motion.drive_to(world, self.motion.stand_clear(world, pose, target), target)
        return f"at {target}", None


class Pickup(Skill):
    action = "pickup"

    def none_candidates(self, world: World) -> list[str]:
        return [o for o in world.active if o != world.held and world.is_accessible(o)]

    def run(self, world: World, target: str) -> tuple[str, Any]:
        if world.held is not None:
            raise Failure("AlreadyHoldingObject", f"already holding {world.held}")
        box = self.container_of(world, target)
        if box in world.env.fixtures and st.is_open(world, box) is False:
            raise Failure("ReceptacleIsClosed", f"{target} is inside the closed {box}")
        cup = st.covering_cup(world, target)
        if cup is not None:
            raise Failure("TargetInaccessible", f"{target} is covered by {cup}")
        self.need_reach(world, target)
        self.motion.grasp(world, target)
        return f"holding {target}", None


class Place(Skill):
    action = "place"

    def none_candidates(self, world: World) -> list[str]:
        out = [f for f in world.env.fixtures if f in world.geometry.regions and world.onto.is_afforded("place", f)]
        return out + [o for o in world.active if instance_symbol(o) in ("bowl", "plate") and o != world.held]

    def run(self, world: World, target: str) -> tuple[str, Any]:
        held = self.need_held(world)
        if target == held:
            raise Failure("InvalidCommand", f"cannot place {held} on itself")
        if target in world.env.fixtures and st.is_open(world, target) is False:
            raise Failure("ReceptacleIsClosed", f"the {target} is closed")
        if target in world.env.movables and not world.is_accessible(target):
            raise Failure("TargetInaccessible", f"{target} is covered")
        self.need_reach(world, target)
        cap = world.cfg["capacity"].get(instance_symbol(target))
        if cap is not None and len(st.contents(world, target)) >= cap:
            raise Failure("ReceptacleIsFull", f"the {target} already holds {cap} object(s)")
        near = self.motion.spot_preference(world, target)
        spot = world.free_spot(target, held, accept=lambda p: self.motion.can_release(world, held, p), near=near)
        if spot is None:  # no free spot at all, or none the arm reaches (release then says so)
            spot = world.free_spot(target, held, near=near)
        if spot is None:
            raise Failure("ReceptacleIsFull", f"no free spot for {held} in/on the {target}")
        self.motion.release(world, held, spot)
        if target == "fridge":
            st.chill_contents(world)
        return f"{held} on/in {target}", None


class _OpenClose(Skill):
    opening = True

    def none_candidates(self, world: World) -> list[str]:
        return [f for f in world.env.fixtures if f in world.onto.group("openable")]

    def run(self, world: World, target: str) -> tuple[str, Any]:
        self.need_reach(world, target)
        fx = world.env.fixtures[target]
        local = "door_hinge" if "door_hinge" in fx.joint_specs_local else "tray_slide"
        spec = fx.joint_specs_local[local]
        goal = spec.open if self.opening else spec.closed
        q = float(world.d.joint(fx.name_of(local)).qpos[0])
        if abs(q - goal) <= world.cfg["already_there"] * abs(spec.open - spec.closed):
            # nothing to do (a scene that starts with the door open): in physics, taking the handle of a
            # door that is already open and following no arc pushed it shut, and the open "failed"
            return f"{target} already {'open' if self.opening else 'closed'}", None
        if not self.opening and local == "door_hinge" and st.door_blockers(world, target, closing=True):
            raise Failure("TargetInaccessible", f"something is blocking the {target} door")
        self.motion.actuate(world, fx.name_of(local), goal, fx.name_of("handle"))
        if not self.opening and target == "fridge":
            st.chill_contents(world)
        return f"{target} {'open' if self.opening else 'closed'}", None


class Open(_OpenClose):
    action = "open"


class Close(_OpenClose):
    action = "close"
    opening = False


class Toggle(Skill):
    action = "toggle"

    def none_candidates(self, world: World) -> list[str]:
        out = []
        for sym in world.onto.group("toggleable"):
            out += world.instances_of(sym)
        return [o for o in out if o != "lever" or st.is_open(world, "fuse_box")]

    def run(self, world: World, target: str) -> tuple[str, Any]:
        cfg = world.cfg
        if target == "lever" and st.is_open(world, "fuse_box") is False:
            raise Failure("TargetInaccessible", "the lever is inside the closed fuse box")
        self.need_reach(world, target)
        device = "color_changer" if target.startswith("button_") else target
        if device in cfg["powered_devices"] and not st.is_powered(world):
            raise Failure("ObjectUnpowered", f"the {device} has no power (the fuse box lever is off)")
        if target == "lever":
            fx = world.env.fixtures["fuse_box"]
            spec = fx.joint_specs_local["lever_hinge"]
            value = spec.closed if st.is_powered(world) else spec.open
            self.motion.actuate(world, fx.name_of("lever_hinge"), value, fx.name_of("lever_site"))
            chilled = st.chill_contents(world)
            return f"power {'on' if st.is_powered(world) else 'off'}" + (
                f"; chilled {chilled}" if chilled else ""
            ), None
        if target.startswith("button_"):
            fx = world.env.fixtures["color_changer"]
            joint = f"{target}_press"
            self.motion.press(world, fx.name_of(joint), fx.joint_specs_local[joint].open, fx.name_of(f"{target}_site"))
            colour = target.removeprefix("button_")
            changed = st.recolour_contents(world, colour)
            return f"recoloured {changed} {colour}", None
        if target in ("microwave", "time_machine"):
            fx = world.env.fixtures[target]
            st.set_display(world, target, True)
            spec = fx.joint_specs_local["start_press"]
            self.motion.press(world, fx.name_of("start_press"), spec.open, fx.name_of("start_site"))
            changed = st.run_device(world, target)
            st.set_display(world, target, False)
            return f"{target} ran" + (f" on {changed}" if changed else " empty or open"), None
        if target in ("lamp", "sink"):  # their switch: the lamp's pole, the tap
            # the lamp's pole from a stance where the base stands out of reach (a corner slot); the tap,
            # in reach from the sink's approach pose, as it always was
            stance = target if target == "lamp" else None
            self.motion.reach(world, world.target_point(target), f"the {target}'s switch", facing(world), stance)
        if target == "lamp":
            st.set_lamp(world, not st.lamp_on(world))
            world.settle()
            return f"lamp {'on' if st.lamp_on(world) else 'off'}", None
        if target == "sink":
            st.set_water(world, not st.water_running(world))
            world.settle()
            return f"water {'on' if st.water_running(world) else 'off'}", None
        raise Failure("InvalidCommand", f"{target} cannot be toggled")


class Pour(Skill):
    action = "pour"

    def none_candidates(self, world: World) -> list[str]:
        return ["sink"] + [o for o in world.active if instance_symbol(o) in world.onto.group("pour_target")]

    def run(self, world: World, target: str) -> tuple[str, Any]:
        held = self.need_held(world)
        if target == held:
            raise Failure("InvalidCommand", f"cannot pour {held} into itself")
        if instance_symbol(held) not in world.onto.group("liquid_container"):
            raise Failure("InvalidCommand", f"{held} cannot hold liquid to pour")
        self.need_reach(world, target)
        self.motion.reach(world, world.hover_point(target), f"over the {target}", DOWN)
        poured = world.devices.has(held, "filled")
        world.devices.set(held, "filled", False)
        if poured and instance_symbol(target) in world.onto.group("liquid_container"):
            world.devices.set(target, "filled")
        world.settle()
        return (f"poured {held} into {target}" if poured else f"{held} was empty"), None


class Fill(Skill):
    action = "fill"

    def run(self, world: World, target: str) -> tuple[str, Any]:
        held = self.need_held(world)
        if instance_symbol(held) not in world.onto.group("liquid_container"):
            raise Failure("InvalidCommand", f"{held} cannot be filled with water")
        self.need_reach(world, target)
        self.motion.reach(world, world.hover_point(target), f"over the {target}", DOWN)
        st.set_water(world, True)
        world.settle()
        world.devices.set(held, "filled")
        st.set_water(world, False)
        return f"{held} filled", None


class Clean(Skill):
    action = "clean"

    def run(self, world: World, target: str) -> tuple[str, Any]:
        held = self.need_held(world)
        self.need_reach(world, target)
        self.motion.reach(world, world.hover_point(target), f"over the {target}", DOWN)
        st.set_water(world, True)
        world.settle()
        world.devices.set(held, "dirty", False)
        world.devices.set(held, "cleaned")
        st.set_water(world, False)
        return f"{held} cleaned", None


class Rotate(Skill):
    action = "rotate"

    def run(self, world: World, target: str) -> tuple[str, Any]:
        x, y, yaw = world.base_pose()
        new = (x, y, yaw + math.radians(ROTATIONS[target]))
        hit = world.base_collides(*new)
        if hit is not None:
            raise Failure("UnsupportedNavigation", f"turning {target} would hit the {hit}")
        self.motion.drive_to(world, new)
        return f"turned {target}", None


class Move(Skill):
    action = "move"

    def run(self, world: World, target: str) -> tuple[str, Any]:
        x, y, yaw = world.base_pose()
        step = world.cfg["robot"]["move_step"] * (1 if target == "forward" else -1)
        new = (x + step * math.cos(yaw), y + step * math.sin(yaw), yaw)
        hit = world.base_collides(*new)
        if hit is not None:
            raise Failure("UnsupportedNavigation", f"moving {target} would hit the {hit}")
        self.motion.drive_to(world, new)
        return f"moved {target}", None


class LookAround(Skill):
    action = "look_around"
    needs_object = False

    def run(self, world: World, target: str) -> tuple[str, Any]:
        views = world.look_around()
        obs = world.observe()
        obs.views = views
        return "four views", obs


class Unsure(Skill):
    action = "unsure"
    needs_object = False

    def run(self, world: World, target: str) -> tuple[str, Any]:
        return "ask the user what they meant", None


SKILLS: tuple[type[Skill], ...] = (
    Goto,
    Pickup,
    Place,
    Open,
    Close,
    Toggle,
    Pour,
    Fill,
    Clean,
    Rotate,
    Move,
    LookAround,
    Unsure,
)
MOTIONS: dict[str, str] = {"fast": "sim.skills:FastMotion", "physics": "sim.physics_motion:PhysicsMotion"}


def skills_for(fidelity: str) -> dict[str, Skill]:
    """The skill table of a fidelity: ``fast`` (kinematic) or ``physics`` (:mod:`sim.physics_motion`)."""
    if fidelity not in MOTIONS:
        raise ValueError(f"unknown fidelity {fidelity!r}; choose one of {sorted(MOTIONS)}")
    module, _, name = MOTIONS[fidelity].partition(":")
    motion = getattr(importlib.import_module(module), name)()
    return {cls.action: cls(motion) for cls in SKILLS}
