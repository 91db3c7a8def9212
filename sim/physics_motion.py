"""Physics fidelity: the skills' motions driven by PandaOmron's own robosuite controllers.

:class:`PhysicsMotion` is the :class:`sim.skills.Motion` of ``World(fidelity="physics")``. Every
motion is a sequence of control steps of the robot's ``HYBRID_MOBILE_BASE`` composite controller
fed the 12-wide action (split read from ``robot._action_split_indexes``: arm OSC, torso joint
position, base joint velocity, gripper), stepping MuJoCo as ``env.step`` does (the controller at
every substep, a new goal at the first) without computing observations. Nothing is teleported
or pinned, with one exception: the fuse box lever is a detent switch (held where the hand left it).

- **base** (``drive_to``): :func:`plan_path` over the floor plan: the straight line if free
  (``World.base_collides`` plus the base's real footprint box against the fixtures' boxes and the
  leaves of open doors; where that finds no way, without the fixtures' boxes), else the shortest
  path through one or two grid waypoints; the velocity controller follows it
  (P control in the base frame; robosuite's base controller input is un-rotated and its joints'
  dry friction fed forward, :meth:`PhysicsMotion._base_action`) and stops within
  ``physics.base.tolerance``. A base that stalls short of the goal is ``UnsupportedNavigation``
  unless it is stopped by a fixture within ``blocked_tolerance`` of it (approach poses of corner
  fixtures overlap the real base's box).
- **arm**: before any reach the kinematic IK of :mod:`sim.arm` checks that the pose exists (else
  ``TargetOutOfRange``, nothing moves) and gives the torso lift, the base roll and the arm posture.
  The roll is bounded by :func:`roll_range`: the base's real footprint box must not go deeper into
  a fixture (``World.base_roll_range``'s clearance circle let plans roll the base into the shelf
  or counter in front, and the arm then stopped short of the object).
  Top-down moves (grasp, place, pour/fill/clean) use the operational-space controller (delta pose in
  the base frame towards a target moving at a capped speed; the IK posture is its null-space
  target). Sideways reaches (handles, buttons, switches), where the OSC from the tucked carry pose
  runs into joint limits, follow a joint-space path to the IK posture, tracked by a joint PD with
  the model's gravity/Coriolis torques written to the arm's torque actuators.
- **pickup** (``grasp``): top-down over the object's centre across its narrow side (of the sides
  up to ``grasp.width_slack`` wider, one where the hand's footprint clears its neighbours; a ball
  at its equator, ``grasp.equator``; or across
  the flat wall panel nearest the robot for rings: mugs, bowls, tape; an upside-down cup across
  the foot on its top), closing fingers squeeze past their stop (``grasp.squeeze``); under an
  overhang (a shelf level, a cabinet, the fridge: ``grasp.front_entry``) the hand goes in front of
  the fixture first and backs out there after; pre-grasp above (reached along a
  joint-space path to its IK posture, ``grasp.joint_pre``, ending ``grasp.hover`` higher and
  going straight down from there: the one path dipped onto a tall box), the OSC's straight descent, close,
  then a probe lift *without any assist*. Success needs contacts of both finger pads with the
  object, fingers stopped by it (not fully closed) and the object risen with the hand; otherwise
  ``ObjectNotPickedUp`` (missed or slipped; the hand opens and goes back). An object wider than
  the open fingers is ``ObjectNotPickedUp`` too. **Weld assist**: only after that check a MuJoCo
  weld equality (``beast_grasp_<body>``, added inactive to the model by :mod:`sim.env`) holds the
  object at the pose it has in the hand; it is switched off before the gripper opens.
- **place** (``release``): the held object goes above the free spot (into a container: in front of
  its opening at the spot's height, then in), is lowered until it touches something, the weld is
  switched off, the gripper opens, the hand retracts. It succeeds only if the object then rests
  on/in a receptacle, within ``place.rest_tolerance`` of the spot in height, and in plan that near
  it or on/in the receptacle the spot is on/in, else ``TargetInaccessible``.
- **open/close/lever** (``actuate``): the handle is grasped (the same two-finger check, then a
  position-only weld assist to the door, tray or lever body) and the part is moved along its path
  from the joint's axis and origin in the model. A door or drawer carries the robot with it (the
  base follows the part's rigid motion: an orbit about the hinge, a shift along the slide, the arm
  holding its posture), and lets go where the base, stopped by a neighbour, falls
  ``articulation.lag_stop`` behind its pose once the part is past ``lag_open`` of its travel;
  afterwards the base goes round the open leaf back to where it started.
  Closing starts by driving to where that motion puts the robot for the door's angle now; where no
  pose near that is clear (a door open from the start, its leaf beside a neighbour), the arm pushes
  the leaf shut as the fuse box's below (``articulation.push_fractions``: all the way, or part of
  it and the rest carried). The
  fuse box lever, and the fuse box door (``articulation.arm_only``: carried, the base met the wall
  or a neighbour and the door stopped near 1 rad, its leaf across the lever; closing from fully
  open, the carried pose was in the wall), are followed by the arm alone, the hand turning with a
  door's leaf, the base standing at a pose (``_reach_stance``) clear of walls, fixtures and open
  leaves (a door's leaf wherever it swings), whose line to the handle passes no other leaf and from
  where the IK reaches the take and the whole arc; with none, ``TargetInaccessible``. The hand
  lets go and comes back round the leaf's free edge; to close, it goes round that edge, closed, and
  pushes the handle along its arc (``articulation.push_lead`` ahead of it). A
  drawer is not taken to close it: the closed fingertips are put against its knob and the base
  pushes it shut (the free tray slid away from the open fingers). The reach to a drawer's knob ends
  with the OSC when the base stopped short of the IK's roll (``grasp.handle_tolerance``). The
  joint must end past the third-of-travel threshold (``state.is_open``), else
  ``TargetInaccessible``; a hand that holds an object cannot take a handle
  (``AlreadyHoldingObject``).
- **toggle** (``press``, ``reach``): closed fingertips approach along the button's travel (a
  switch: the robot's heading) and push the button, straight in (joint paths over ``grasp.entry_leg`` legs), until its joint travels or
  the fingertips touch the button body; a lamp or tap switch
  counts when the hand touches its fixture near the switch point; else ``TargetOutOfRange``.
- **pour/fill/clean** (``reach`` with the held object and a downward axis): the held object is
  taken over the target and held; the skill changes device state only if the object got there
  (distance read from MuJoCo), else ``TargetOutOfRange``.

``World.settle`` in this fidelity runs control steps holding the robot where it is;
``World.reset`` calls :meth:`PhysicsMotion.reset` (the controllers' goals set to the robot as reset,
nothing of the last episode kept). The motions
refuse a world in another fidelity (``UnsupportedAction``). Every number lives in
``conf/scene/default.yaml`` under ``physics``. ``PhysicsMotion.steps`` counts control steps;
``PhysicsMotion.observer(world)`` (if set) is called after each one (videos).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from sim import state as st
from sim.arm import GRIP_SITE
from sim.objects import instance_symbol
from sim.skills import DOWN, SLIPPED, Failure, Motion, facing

if TYPE_CHECKING:  # pragma: no cover
    from sim.world import World

EEF_BODY = "gripper0_right_eef"
PADS = ("gripper0_right_finger1_pad_collision", "gripper0_right_finger2_pad_collision")
RINGS = ("mug", "bowl", "plate", "tape")  # grasped over their wall (the upside-down cup: across its foot)
WELD_PREFIX = "beast_grasp_"
ARM_BASE_BODY = "robot0_link0"
_SPHERE_DIRS = np.array(
    [[math.cos(a), math.sin(a), 0.0] for a in np.linspace(0.0, 2 * math.pi, 16, endpoint=False)]
    + [[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]]
)


class StoppedShort(Failure):
    """The hand stopped short of a grasp (the arm blocked on the way, or its controller stalled): the
    fingers are not closed on nothing (that was reported as a slipped grasp)."""


def _wrap(a: float) -> float:
    return float((a + math.pi) % (2 * math.pi) - math.pi)


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _axis_angle(R: np.ndarray) -> np.ndarray:
    """Axis-angle vector of a rotation matrix."""
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, R.reshape(-1))
    v = np.zeros(3)
    mujoco.mju_quat2Vel(v, q, 1.0)
    return v


def down_grip(u: np.ndarray) -> np.ndarray:
    """Grip-site orientation pointing down with the fingers closing along horizontal ``u``."""
    x = np.array([u[0], u[1], 0.0])
    x /= max(np.linalg.norm(x), 1e-9)
    z = np.array([0.0, 0.0, -1.0])
    return np.column_stack([x, np.cross(z, x), z])


def plan_path(
    world: World, start: tuple, goal: tuple, doors: bool = True, boxes: bool = True
) -> list[tuple[float, float, float]] | None:
    """Base poses to drive through: straight if free, else via one or two grid waypoints (shortest).

    Obstacles are the fixtures' footprints (``World.base_collides``) and, with ``doors``, the
    leaves of open doors against the base's real footprint box (``physics.base.footprint``); with
    ``boxes``, also that box against the fixtures' boxes (:func:`box_check`), and where that finds
    no way, the way without it (the clearance circle alone, as before).
    """
    way = _plan_way(world, start, goal, doors, True) if boxes else None
    return way if way is not None else _plan_way(world, start, goal, doors, False)


def _plan_way(
    world: World, start: tuple, goal: tuple, doors: bool, boxes: bool
) -> list[tuple[float, float, float]] | None:
    """:func:`plan_path` with the fixtures' boxes checked (``boxes``) or not."""
    pc = world.cfg["physics"]["base"]
    yaw = goal[2]
    s, g = np.array(start[:2]), np.array(goal[:2])
    segs = door_segments(world) if doors else []
    mid = start[2] + 0.5 * _wrap(yaw - start[2])
    checks = [footprint_check(world, a, segs, boxes) for a in ((yaw, start[2], mid) if doors else (yaw,))]

    def collides(x: float, y: float) -> str | None:  # the base turns on the way: its headings then
        for check in checks:
            hit = check(x, y)
            if hit is not None:
                return hit
        return None

    hit_start = collides(start[0], start[1])
    hit_goal = collides(goal[0], goal[1])
    prefix: list[tuple[float, float, float]] = []
    if hit_start is not None and hit_start.endswith(" door"):  # next to an open door: step off its leaf first
        name, a, b = next(dd for dd in segs if f"{dd[0]} door" == hit_start)
        t = np.clip(np.dot(s - a, b - a) / max(np.dot(b - a, b - a), 1e-9), 0.0, 1.0)
        away = s - (a + t * (b - a))
        away /= max(np.linalg.norm(away), 1e-9)
        for k in range(1, 9):
            q = s + away * 0.05 * k
            if collides(float(q[0]), float(q[1])) is None:
                prefix = [(float(q[0]), float(q[1]), yaw)]
                rest = _plan_way(world, prefix[0], goal, True, boxes)
                return None if rest is None else prefix + rest
        return None

    def free(a: np.ndarray, b: np.ndarray) -> bool:
        n = max(int(np.linalg.norm(b - a) / pc["check_step"]), 1)
        for t in np.linspace(0.0, 1.0, n + 1):
            p = a + t * (b - a)
            hit = collides(float(p[0]), float(p[1]))
            if hit is None:
                continue
            near_s, near_g = np.linalg.norm(p - s), np.linalg.norm(p - g)
            if (hit_start is not None and near_s < pc["escape"]) or (hit == hit_goal and near_g < pc["escape"]):
                continue  # leaving a pose that touches something, or arriving at one that touches that fixture
            return False
        return True

    if free(s, g):
        return [goal]
    half = world.cfg["room"]["half_size"]
    ticks = np.arange(-half + 0.4, half - 0.39, pc["grid"])
    grid = [np.array([x, y]) for x in ticks for y in ticks if collides(float(x), float(y)) is None]
    best, cost = None, np.inf
    from_s = [w for w in grid if free(s, w)]
    to_g = [w for w in grid if free(w, g)]
    for w in from_s:
        if any(np.array_equal(w, v) for v in to_g):
            c = np.linalg.norm(w - s) + np.linalg.norm(g - w)
            if c < cost:
                best, cost = [w], c
    if best is None:
        for a in from_s:
            for b in to_g:
                c = np.linalg.norm(a - s) + np.linalg.norm(b - a) + np.linalg.norm(g - b)
                if c < cost and free(a, b):
                    best, cost = [a, b], c
    if best is None:
        return None
    return [(float(w[0]), float(w[1]), yaw) for w in best] + [goal]


def footprint_check(
    world: World, yaw: float, doors: list | None = None, boxes: bool = False, circle: bool = True
) -> Callable[[float, float], str | None]:
    """``collides(x, y)`` at heading ``yaw``: ``World.base_collides`` (not without ``circle``) plus the
    leaves of open doors; with ``boxes``, also the base's real footprint box against the fixtures'
    boxes (:func:`box_check`)."""
    pc = world.cfg["physics"]["base"]
    doors = door_segments(world) if doors is None else doors
    x0, x1, y0, y1 = base_footprint(world)
    mg = pc["door_margin"]
    Rt = _rz(-yaw)[:2, :2]
    samples = [(name, np.linspace(a, b, 24)) for name, a, b in doors]
    box = box_check(world, yaw) if boxes else None

    def collides(x: float, y: float) -> str | None:
        hit = world.base_collides(x, y, yaw) if circle else None
        if hit is not None:
            return hit
        for name, pts in samples:  # the base's real footprint (a rectangle) against the leaf
            loc = (pts - np.array([x, y])) @ Rt.T
            dx = np.maximum(np.maximum(x0 - loc[:, 0], loc[:, 0] - x1), 0.0)
            dy = np.maximum(np.maximum(y0 - loc[:, 1], loc[:, 1] - y1), 0.0)
            if float(np.min(np.hypot(dx, dy))) < mg:
                return f"{name} door"
        return None if box is None else box(x, y)

    return collides


def base_footprint(world: World) -> tuple[float, float, float, float]:
    """``physics.base.footprint`` (x0, x1, y0, y1, base frame), grown to take in what the hand holds.

    A plate held at its rim sticks out of the hand up to 0.2 m: 4 cm past the box's front at the
    carry pose, where the drive to the table took it into the microwave's corner and knocked it out
    of the fingers (bench_physics seed 50). The held object's collision geoms, where they are now.
    """
    x0, x1, y0, y1 = (float(v) for v in world.cfg["physics"]["base"]["footprint"])
    if world.held is None or world.held not in world.contact_geoms:
        return x0, x1, y0, y1
    bp, bR = PhysicsMotion._base_frame(world)
    loc = (PhysicsMotion._corners(world, world.held) - bp) @ bR
    lo, hi = loc.min(0), loc.max(0)
    return min(x0, float(lo[0])), max(x1, float(hi[0])), min(y0, float(lo[1])), max(y1, float(hi[1]))


def box_check(world: World, yaw: float, skip: str | None = None) -> Callable[[float, float], str | None]:
    """``overlaps(x, y)``: the first fixture (but ``skip``) whose box the base's real footprint box at
    (x, y, ``yaw``) overlaps by more than ``physics.base.box_allowance`` (separating axes: both boxes'
    edges), or None.

    ``World.base_collides``' clearance circle (0.35 m round a point 0.2 m behind the base) leaves the
    front of the 1.0 x 0.5 m box free: a drive planned past a shelf met its bottom board with the
    base's feet (seed 25, a cabinet door carried open).
    """
    pc = world.cfg["physics"]["base"]
    x0, x1, y0, y1 = base_footprint(world)
    u, v = np.array([math.cos(yaw), math.sin(yaw)]), np.array([-math.sin(yaw), math.cos(yaw)])
    off = u * (x0 + x1) / 2 + v * (y0 + y1) / 2
    hx, hy = (x1 - x0) / 2, (y1 - y0) / 2
    names, centres, axes, reach = [], [], [], []
    for name, fx in world.env.fixtures.items():
        if name == skip:
            continue
        bid = world.env.fixture_body_ids[name]
        R = world.d.xmat[bid].reshape(3, 3)[:2, :2]
        fu, fv = R[:, 0], R[:, 1]
        ex, ey = fx.size[1] / 2, fx.size[0] / 2
        A = np.array([u, v, fu, fv])  # the four candidate separating axes
        names.append(name)
        centres.append(world.d.xpos[bid][:2].copy())
        axes.append(A)
        reach.append(hx * np.abs(A @ u) + hy * np.abs(A @ v) + ex * np.abs(A @ fu) + ey * np.abs(A @ fv))
    if not names:
        return lambda x, y: None
    C, Ax = np.array(centres), np.array(axes)
    lim = np.array(reach) - float(pc["box_allowance"])

    def overlaps(x: float, y: float) -> str | None:
        d = np.array([x, y]) + off - C
        inside = np.all(np.abs(np.einsum("nak,nk->na", Ax, d)) < lim, axis=1)
        k = np.flatnonzero(inside)
        return names[int(k[0])] if k.size else None

    return overlaps


def _footprint_points(world: World) -> np.ndarray:
    """Points on the outline of the base's real footprint box (base frame, x forward)."""
    x0, x1, y0, y1 = base_footprint(world)
    u, v = np.linspace(x0, x1, 14), np.linspace(y0, y1, 8)
    return np.vstack(
        [
            np.column_stack([u, np.full_like(u, y0)]),
            np.column_stack([u, np.full_like(u, y1)]),
            np.column_stack([np.full_like(v, x0), v]),
            np.column_stack([np.full_like(v, x1), v]),
        ]
    )


def footprint_overlap(world: World, x: float, y: float, yaw: float, skip: str | None = None) -> int:
    """How many outline points of the real footprint at (x, y, yaw) lie inside a fixture's box (but ``skip``'s)."""
    pts = _footprint_points(world) @ _rz(yaw)[:2, :2].T + np.array([x, y])
    n = 0
    for name, fx in world.env.fixtures.items():
        if name == skip:
            continue
        bid = world.env.fixture_body_ids[name]
        p, R = world.d.xpos[bid][:2], world.d.xmat[bid].reshape(3, 3)[:2, :2]
        local = (pts - p) @ R
        ext = np.array([fx.size[1] / 2, fx.size[0] / 2])
        n += int(np.sum(np.all(np.abs(local) <= ext, axis=1)))
    return n


def roll_range(world: World) -> tuple[float, float]:
    """``World.base_roll_range`` for the real base: how far it can roll back and forth along its
    heading before its footprint box enters a fixture (deeper than it already is)."""
    x, y, yaw = world.base_pose()
    lo, hi = world.base_roll_range()  # walls and the clearance circle
    now = footprint_overlap(world, x, y, yaw)
    out = []
    for sign, limit in ((-1.0, -lo), (1.0, hi)):
        free = 0.0
        for s in np.arange(0.01, limit + 1e-9, 0.01):
            if footprint_overlap(world, x + sign * s * math.cos(yaw), y + sign * s * math.sin(yaw), yaw) > now:
                break
            free = float(s)
        out.append(sign * free)
    return out[0], out[1]


def free_near(world: World, pose: tuple[float, float, float]) -> tuple[float, float, float]:
    """``pose``, or the nearest pose (same heading, within 0.5 m) clear of open door leaves."""
    collides = footprint_check(world, pose[2])
    hit = collides(pose[0], pose[1])
    if hit is None or not hit.endswith(" door"):
        return pose
    for r in np.arange(0.05, 0.51, 0.05):
        for a in np.linspace(0, 2 * math.pi, 16, endpoint=False):
            x, y = pose[0] + r * math.cos(a), pose[1] + r * math.sin(a)
            if collides(x, y) is None:
                return (float(x), float(y), pose[2])
    return pose


def clear_sight(
    world: World,
    pose: tuple[float, float, float],
    aim: np.ndarray | None = None,
    reaches: Callable[[tuple[float, float, float]], bool] | None = None,
    band: float | None = None,
) -> tuple[float, float, float]:
    """A pose for a destination ``pose`` (``goto``, a viewpoint) whose base box is clear of open door
    leaves and from whose centre the point ``robot.approach_distance`` ahead of ``pose`` (a fixture's
    front face, for an approach pose) is in sight past them, at ``pose``'s heading or else facing that
    point: the nearest such within ``physics.base.clear_sight`` m; else :func:`free_near`'s pose (turned
    to face the bowl in the fridge, 0.28 rad off the approach's heading, the arm fell 6 cm short of it).

    The fridge's approach pose is inside its leaf's swing once the door was opened from there (the base
    carried it 0.48 m aside, stopped at 0.77 of 1.6 rad by the colour changer beside it): driving back
    onto it pushed the door shut, and the clear pose nearest it, on the leaf's outer side, saw nothing
    of the inside and stood 1.30 m from the bowl in it (Table 4 pickup_deliver-000). The small doors the
    arm opens alone (``articulation.arm_only``: up on a counter, the fuse box's on the wall) are left
    out: the microwave's open leaf was inside the box's margin at its approach pose, and the bread put
    in from the pose stood clear instead came to rest 0.14 m off its spot.

    ``aim`` (an object inside the fixture the goto is for), ``reaches`` (whether the arm reaches it
    from a pose) and ``band`` (the fixture's half width): the nearest clear pose in sight of ``aim``,
    at most ``band`` to either side of ``pose``'s line, that ``reaches`` says yes to, of the first
    ``physics.base.clear_reach_tries`` such; else the pose chosen without them. The nearest clear
    pose left the arm 0.04 m short of the bowl on the fridge's shelf and each retry of the pickup
    went back there (Table 4 pickup_deliver-000); the band because the IK knows no walls (it said yes
    from 0.66 m beside the fridge, the hand through its side wall). Where the leaf stopped across the
    front (0.9 rad, pour_container-001) no clear pose reaches."""
    segs = _sight_leaves(world)
    hit = footprint_check(world, pose[2], segs)(pose[0], pose[1])
    if hit is None or not hit.endswith(" door"):
        return pose
    found = _nearest_clear(
        world,
        pose,
        _look_point(world, pose, aim),
        segs,
        (0.05, float(world.cfg["physics"]["base"]["clear_sight"])),
        lambda x, y, yaw: footprint_check(world, yaw, segs)(x, y) is None,
        reaches,
        band,
    )
    if found is not None:
        return found if found is not False else clear_sight(world, pose)
    return clear_sight(world, pose) if reaches is not None else free_near(world, pose)


def _sight_leaves(world: World) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """The open leaves a goto's pose must keep clear of and see past (``door_segments`` but the small
    doors the arm opens alone, ``articulation.arm_only``)."""
    small = world.cfg["physics"]["articulation"].get("arm_only", [])
    return [sg for sg in door_segments(world) if sg[0] not in small]


def _look_point(world: World, pose: tuple[float, float, float], aim: np.ndarray | None) -> np.ndarray:
    """The floor point a goto's pose must see: ``aim``'s, or ``robot.approach_distance`` ahead of ``pose``."""
    if aim is not None:
        return np.asarray(aim, dtype=float)[:2]
    ahead = float(world.cfg["robot"]["approach_distance"])
    return np.array(pose[:2]) + ahead * np.array([math.cos(pose[2]), math.sin(pose[2])])


def _nearest_clear(
    world: World,
    pose: tuple[float, float, float],
    look: np.ndarray,
    segs: list,
    rings: tuple[float, float],
    clear: Callable[[float, float, float], bool],
    reaches: Callable[[tuple[float, float, float]], bool] | None,
    band: float | None,
) -> tuple[float, float, float] | bool | None:
    """The nearest pose round ``pose`` (rings every ``rings[0]`` m out to ``rings[1]``, 24 directions) at
    most ``band`` to either side of its line, whose line to ``look`` passes the leaves ``segs``, and that
    ``clear`` (x, y, yaw) says yes to at ``pose``'s heading or else facing ``look``; of those, the first
    ``reaches`` says yes to. False: ``physics.base.clear_reach_tries`` of them did not reach; None: none."""
    step, far = rings
    tries = int(world.cfg["physics"]["base"]["clear_reach_tries"])
    for r in np.arange(step, far + 1e-6, step):
        for a in np.linspace(0, 2 * math.pi, 24, endpoint=False):
            xy = np.array([pose[0] + r * math.cos(a), pose[1] + r * math.sin(a)])
            if band is not None and abs(r * math.sin(a - pose[2])) > band:
                continue
            if any(_segment_distance(xy, look, p, q) < 0.02 for _, p, q in segs):
                continue
            for yaw in (pose[2], math.atan2(look[1] - xy[1], look[0] - xy[0])):
                if clear(float(xy[0]), float(xy[1]), yaw):
                    cand = (float(xy[0]), float(xy[1]), yaw)
                    if reaches is None or reaches(cand):
                        return cand
                    tries -= 1
                    if tries <= 0:
                        return False
                    break
    return None


def clear_of_fixtures(
    world: World,
    pose: tuple[float, float, float],
    own: str | None = None,
    aim: np.ndarray | None = None,
    reaches: Callable[[tuple[float, float, float]], bool] | None = None,
    band: float | None = None,
) -> tuple[float, float, float]:
    """``pose``, or where the base's real footprint box at ``pose`` goes into another fixture's box
    than ``own`` (the one the goto is for), the nearest pose within ``physics.base.clear_boxes`` m
    whose box is clear of every fixture's but ``own``'s, of the room's walls and of open door leaves,
    from whose centre ``aim`` (default: the point ``robot.approach_distance`` ahead of ``pose``, the
    fixture's front face) is in sight past the leaves, at ``pose``'s heading or else facing ``aim``,
    at most ``band`` to either side of ``pose``'s line, and that ``reaches`` says yes to (of the first
    ``physics.base.clear_reach_tries`` such; none: ``pose``), as :func:`clear_sight` for door leaves.

    A fixture in a room corner faces the room diagonally; its approach pose, 0.5 m out from its front,
    puts the front corner of the 1.0 x 0.5 m box into a neighbour along either wall (the shelf in
    slot 15, the cabinet in slot 3: 4 of the box's outline points in the cabinet). The base, planned
    there past the neighbour by the clearance circle's allowance near the goal, met the neighbour's
    stand with its feet and stopped 0.35-0.70 m short, and the goto failed (7 Table 4 missions, all
    at a corner shelf: color_deliver-023 at the shelf in slot 15 with the tape, 0.43 m short)."""
    pc = world.cfg["physics"]["base"]
    far = float(pc.get("clear_boxes", 0.0))
    if far <= 0 or box_check(world, pose[2], skip=own)(pose[0], pose[1]) is None:
        return pose
    segs = _sight_leaves(world)
    half = float(world.cfg["room"]["half_size"])
    corners = _footprint_points(world)[[0, 13, 14, 27]]  # the box's four corners (base frame)

    def clear(x: float, y: float, yaw: float) -> bool:
        pts = corners @ _rz(yaw)[:2, :2].T + np.array([x, y])
        if np.any(np.abs(pts) >= half):
            return False
        if footprint_check(world, yaw, segs, circle=False)(x, y) is not None:  # a leaf
            return False
        return box_check(world, yaw, skip=own)(x, y) is None

    found = _nearest_clear(world, pose, _look_point(world, pose, aim), segs, (0.02, far), clear, reaches, band)
    return found if isinstance(found, tuple) else pose


def _segment_distance(p: np.ndarray, q: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """The least distance between the floor-plan segments p-q and a-b (0 where they cross)."""

    def cross(u: np.ndarray, v: np.ndarray) -> float:
        return float(u[0] * v[1] - u[1] * v[0])

    d1, d2 = cross(q - p, a - p), cross(q - p, b - p)
    d3, d4 = cross(b - a, p - a), cross(b - a, q - a)
    if d1 * d2 < 0 and d3 * d4 < 0:
        return 0.0

    def to_segment(x: np.ndarray, u: np.ndarray, v: np.ndarray) -> float:
        uv = v - u
        t = min(max(float((x - u) @ uv) / max(float(uv @ uv), 1e-12), 0.0), 1.0)
        return float(np.linalg.norm(x - (u + t * uv)))

    return min(to_segment(p, a, b), to_segment(q, a, b), to_segment(a, p, q), to_segment(b, p, q))


def leaf_segment(world: World, fixture: str) -> tuple[np.ndarray, np.ndarray]:
    """The floor-plan segment (hinge to free edge) of ``fixture``'s door leaf where it is now."""
    m, d = world.m, world.d
    fx = world.env.fixtures[fixture]
    b = m.body(fx.name_of("door")).id
    R = d.xmat[b].reshape(3, 3)
    width = 2 * float(m.geom_size[m.geom(fx.name_of("door")).id][1])
    return d.xpos[b][:2].copy(), (d.xpos[b] + R @ np.array([0.0, width, 0.0]))[:2]


def _at_joint_values(world: World, joint: str, values, read: Callable[[], Any]) -> list[Any]:
    """``read()`` with ``joint`` set to each of ``values`` in turn (kinematics only); its value now is put back."""
    m, d = world.m, world.d
    adr = m.jnt_qposadr[m.joint(joint).id]
    q0 = float(d.qpos[adr])
    out = []
    try:
        for v in values:
            d.qpos[adr] = v
            mujoco.mj_kinematics(m, d)
            out.append(read())
    finally:
        d.qpos[adr] = q0
        mujoco.mj_kinematics(m, d)
    return out


def door_segments(world: World) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """Floor-plan segments (hinge to free edge) of the doors that stand open now."""
    return [(name, *leaf_segment(world, name)) for name in world.env.fixtures if leaf_open(world, name)]


def _joint_spec(world: World, joint: str, fixture: str):
    """The ``JointSpec`` (closed and open values) of ``fixture``'s model joint ``joint``."""
    fx = world.env.fixtures[fixture]
    return fx.joint_specs_local[joint.removeprefix(fx.naming_prefix)]


def leaf_open(world: World, fixture: str) -> bool:
    """Whether ``fixture`` has a door leaf that stands open (more than 0.05 rad)."""
    fx = world.env.fixtures[fixture]
    return "door_hinge" in fx.joint_specs_local and abs(float(world.d.joint(fx.name_of("door_hinge")).qpos[0])) >= 0.05


class PhysicsMotion(Motion):
    """Controller-driven motion through physics (see the module docstring)."""

    def __init__(self) -> None:
        self.steps = 0
        self.observer: Callable[[World], None] | None = None
        self._grip = -1.0  # gripper command: -1 open, +1 close
        self._moving: int | None = None  # qpos address of a detent joint the hand is moving now
        self._entry_point: np.ndarray | None = None  # the grasp's way in under an overhang (None: from above)
        self.grasp_kind = ""  # the last grasp: "top" (hand pointing down) or "side" (level, under a low board)
        # (the pose stand_clear gave, the pose it had before clear_of_fixtures moved it), for drive_to
        self._off_neighbours: tuple[tuple[float, float, float], tuple[float, float, float]] | None = None

    # -- plumbing ----------------------------------------------------------------------------
    @staticmethod
    def pc(world: World) -> dict[str, Any]:
        return world.cfg["physics"]

    def reset(self, world: World) -> None:
        """After ``World.reset`` (robot in the carry pose, nothing held): the controllers' goals are
        set to the robot as it is now, and nothing of the last episode is kept (held orientation,
        weld, gripper command, posture, torso goal). Before, the torso controller still drove to the
        height the last episode left it at, and a shelf grasp that works in a fresh world failed
        in the next episode of the same world (missions run one world, reset per mission)."""
        world._physics_hold_R = None
        world._physics_weld = None
        self._grip = -1.0
        self._moving = None
        self._entry_point = None
        for k in ("_torso_goal", "_roll_goal"):
            self.__dict__.pop(k, None)
        if world.fidelity != "physics":
            return
        ctx = self._ctx(world)
        self._posture(world, None)
        # the controllers' own copies of the robot's state (joints, hand pose, base origin) are the last
        # episode's until they next update: resetting the goals from them left the hand's, torso's and
        # base's goals where the last episode ended, and the same scene went differently after another
        # (a side grasp of a can on the shelf held alone, slipped after a bottle's). Read them fresh first.
        mujoco.mj_forward(world.m, world.d)
        composite = ctx["robot"].composite_controller
        composite.update_state()
        for controller in composite.part_controllers.values():
            controller.update(force=True)
        composite.reset()
        self._squeeze(world)  # the gripper's command range as every grasp sets it (the reset restored the model's)
        self._open_ramp(ctx["robot"])

    def _open_ramp(self, robot: Any) -> None:
        """The gripper's command ramp at "open", as the hand is after a reset.

        robosuite's Panda gripper turns the -1/+1 action into a command that moves 0.2 a step
        towards it (``current_action``, kept on the gripper model). It was whatever the last
        episode left (closed after a grasp) or, in a new world, zero (half shut), so the fingers
        closed for the first steps of an episode by an amount that depended on what ran before,
        and the same seed went differently after other seeds in the same world (bench_physics).
        """
        for gripper in robot.gripper.values():
            gripper.current_action = np.zeros(gripper.dof)
            for _ in range(int(math.ceil(1.0 / float(getattr(gripper, "speed", 1.0)))) + 1):
                gripper.format_action(np.full(gripper.dof, self._grip))

    def _ctx(self, world: World) -> dict[str, Any]:
        if world.fidelity != "physics":
            raise Failure("UnsupportedAction", "physics motions need World(fidelity='physics')")
        ctx = getattr(world, "_physics_ctx", None)
        if ctx is not None and ctx["env"] is world.env:
            return ctx
        m, env = world.m, world.env
        robot = env.robots[0]
        welds = {}
        for i in range(m.neq):
            name = m.equality(i).name
            if name.startswith(WELD_PREFIX):
                welds[int(m.eq_obj2id[i])] = i
        pads = [m.geom(n).id for n in PADS]
        ctx = {
            "env": env,
            "robot": robot,
            "split": robot._action_split_indexes,
            "osc": robot.part_controllers["right"],
            "substeps": int(round(env.control_timestep / env.model_timestep)),
            "welds": welds,
            "eef": m.body(EEF_BODY).id,
            "site": m.site(GRIP_SITE).id,
            "pads": pads,
            "hand_bodies": {
                int(m.geom_bodyid[g]) for g in range(m.ngeom) if m.body(m.geom_bodyid[g]).name.startswith("gripper0_")
            },
        }
        ctx["base_bodies"] = {world._base_bid, *[b for b in range(m.nbody) if m.body(b).name.startswith("mobilebase0")]}
        ctx["robot_bodies"] = {
            b for b in range(m.nbody) if m.body(b).name.startswith(("robot0_", "gripper0_", "mobilebase0"))
        }
        fixture_roots = set(world.env.fixture_body_ids.values())
        ctx["fixture_boxes"] = np.array(
            [
                g
                for g in range(m.ngeom)
                if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
                and m.geom_contype[g] + m.geom_conaffinity[g] > 0
                and self._root_in(m, int(m.geom_bodyid[g]), fixture_roots)
            ],
            dtype=int,
        )
        ctx["carry"] = self._carry_pose(world)
        ctx["arm_dadr"] = np.array([m.jnt_dofadr[m.joint(f"robot0_joint{i}").id] for i in range(1, 8)])
        ctx["arm_act"] = np.array([m.actuator(f"robot0_torq_j{i}").id for i in range(1, 8)])
        bj = [
            m.joint(j).id
            for j in (
                "mobilebase0_joint_mobile_forward",
                "mobilebase0_joint_mobile_side",
                "mobilebase0_joint_mobile_yaw",
            )
        ]
        ba = [
            m.actuator(a).id
            for a in (
                "mobilebase0_actuator_mobile_forward",
                "mobilebase0_actuator_mobile_side",
                "mobilebase0_actuator_mobile_yaw",
            )
        ]
        ctx["deadband"] = np.array([m.dof_frictionloss[m.jnt_dofadr[j]] for j in bj]) / m.actuator_gainprm[ba, 0]
        ctx["base_range"] = m.actuator_ctrlrange[ba, 1]
        ctx["dof_of"] = {int(m.jnt_qposadr[j]): int(m.jnt_dofadr[j]) for j in range(m.njnt)}
        world._physics_ctx = ctx
        return ctx

    @staticmethod
    def _carry_pose(world: World) -> tuple[np.ndarray, np.ndarray]:
        """The grip site's pose in the base frame with the arm in ``robot.arm_carry_qpos``, torso down."""
        m, d = world.m, world.d
        q0 = d.qpos.copy()
        d.qpos[world._torso_qadr] = 0.0
        d.qpos[world._arm_qadr] = world.cfg["robot"]["arm_carry_qpos"]
        mujoco.mj_kinematics(m, d)
        p, R = PhysicsMotion._base_frame(world)
        sid = m.site(GRIP_SITE).id
        pos = R.T @ (d.site_xpos[sid] - p)
        ori = R.T @ d.site_xmat[sid].reshape(3, 3)
        d.qpos[:] = q0
        mujoco.mj_kinematics(m, d)
        return pos, ori

    @staticmethod
    def _base_frame(world: World) -> tuple[np.ndarray, np.ndarray]:
        b = world._base_bid
        return world.d.xpos[b].copy(), world.d.xmat[b].reshape(3, 3).copy()

    def _grip_pose(self, world: World) -> tuple[np.ndarray, np.ndarray]:
        sid = self._ctx(world)["site"]
        return world.d.site_xpos[sid].copy(), world.d.site_xmat[sid].reshape(3, 3).copy()

    def _torso(self, world: World) -> float:
        return float(world.d.qpos[world._torso_qadr])

    def step(
        self,
        world: World,
        arm: np.ndarray | None = None,
        torso: float | None = None,
        base: np.ndarray | None = None,
        arm_q: np.ndarray | None = None,
    ) -> None:
        """One control step: the 12-wide action through the robot's controllers, substeps as env.step.

        ``arm_q``: track these arm joint values instead of the OSC goal (joint PD with the
        model's gravity and Coriolis terms, written to the arm's torque actuators each substep).
        """
        ctx = self._ctx(world)
        robot, split = ctx["robot"], ctx["split"]
        a = np.zeros(world.env.action_dim)
        if arm is not None:
            a[slice(*split["right"])] = arm
        tq = self._torso(world) if torso is None else torso
        lo, hi = split["torso"]
        a[lo:hi] = np.clip((tq - self._torso(world)) / self.pc(world)["arm"]["torso_step"], -1, 1)
        if base is not None:
            a[slice(*split["base"])] = self._base_action(world, base)
        a[slice(*split["right_gripper"])] = self._grip
        a[-1] = -1.0  # arm mode: the OSC goal follows the achieved pose
        m, d = world.m, world.d
        detents = [(q, ctx["dof_of"][q], v) for q, v in world.joint_targets.items() if q != self._moving]
        lite = world.env.lite_physics
        every = max(1, int(self.pc(world).get("control_every", 1)))
        for i in range(ctx["substeps"]):
            if lite:
                mujoco.mj_step1(m, d)
            else:
                mujoco.mj_forward(m, d)
            if i % every == 0:  # the controllers' torques held for ``every`` substeps (zero-order hold)
                robot.control(a, policy_step=i == 0)
            if arm_q is not None:
                jc = self.pc(world)["arm"]
                q, qd = d.qpos[world._arm_qadr], d.qvel[ctx["arm_dadr"]]
                tau = jc["joint_kp"] * (arm_q - q) - jc["joint_kd"] * qd + d.qfrc_bias[ctx["arm_dadr"]]
                lim = m.actuator_ctrlrange[ctx["arm_act"]]
                d.ctrl[ctx["arm_act"]] = np.clip(tau, lim[:, 0], lim[:, 1])
            if lite:
                mujoco.mj_step2(m, d)
            else:
                mujoco.mj_step(m, d)
            for qa, dof, v in detents:  # a detent switch (the fuse box lever) stays where it was thrown
                d.qpos[qa], d.qvel[dof] = v, 0.0
        mujoco.mj_kinematics(m, d)
        self.steps += 1
        if self.observer is not None:
            self.observer(world)

    def _base_action(self, world: World, v: np.ndarray) -> np.ndarray:
        """The base controller's input for velocities (forward, left, yaw) in the base's own frame.

        The forward/side joints slide in the base's parent frame; robosuite's
        ``MobileBaseJointVelocityController`` turns its input by minus the yaw it has turned since
        its reset. Both rotations are undone here, so ``v`` means what it says at any heading.
        """
        ctrl = self._ctx(world)["robot"].part_controllers["base"]
        _, ori = ctrl.get_base_pose()
        theta = _yaw_of(ori) - _yaw_of(ctrl.init_ori)
        psi = float(world.d.qpos[world._base_qadr[2]])
        vj = np.array([*(_rz(psi)[:2, :2] @ np.asarray(v[:2], dtype=float)), float(v[2])])
        # the joints' dry friction eats frictionloss/kv of the velocity command: feed it forward
        vj = vj + self._ctx(world)["deadband"] * np.tanh(vj / self.pc(world)["base"]["deadband_smooth"])
        return np.array([*(_rz(theta)[:2, :2] @ vj[:2]), vj[2]]) / self._ctx(world)["base_range"]

    def _arm_action(self, world: World, pos: np.ndarray, R: np.ndarray) -> np.ndarray:
        """OSC delta (base frame, normalised) from the grip pose now towards ``pos``/``R`` (world)."""
        osc = self._ctx(world)["osc"]
        bp, bR = self._base_frame(world)
        gp, gR = self._grip_pose(world)
        dp = bR.T @ (pos - gp)
        dr = bR.T @ _axis_angle(R @ gR.T)
        out_max = np.abs(np.asarray(osc.output_max, dtype=float))
        return np.clip(np.concatenate([dp, dr]) / out_max, -1.0, 1.0)

    def _near_pose(self, world: World, pos: np.ndarray, R: np.ndarray, within: tuple[float, float]) -> bool:
        """Whether the grip is within ``within`` (metres, degrees) of ``pos`` / ``R`` (world)."""
        gp, gR = self._grip_pose(world)
        turn = math.degrees(float(np.linalg.norm(_axis_angle(R @ gR.T))))
        return float(np.linalg.norm(pos - gp)) <= float(within[0]) and turn <= float(within[1])

    def hold(self, world: World, n: int) -> None:
        """``n`` control steps with the arm where it is and the base still."""
        gp, gR = self._grip_pose(world)
        bp, bR = self._base_frame(world)
        lp, lR = bR.T @ (gp - bp), bR.T @ gR
        for _ in range(n):
            bp, bR = self._base_frame(world)
            self.step(world, arm=self._arm_action(world, bp + bR @ lp, bR @ lR), base=np.zeros(3))

    def settle(self, world: World, steps: int | None = None) -> None:
        """``World.settle`` in this fidelity: control steps (``steps`` substeps' worth) holding the robot."""
        n = int(steps if steps is not None else world.cfg["physics"]["settle_steps"])
        self.hold(world, max(1, n // self._ctx(world)["substeps"]))

    # -- arm ---------------------------------------------------------------------------------
    def move_grip(
        self,
        world: World,
        pos: np.ndarray,
        R: np.ndarray,
        speed: float | None = None,
        tol: float | None = None,
        torso: float | None = None,
        roll: float | None = None,
        max_steps: int | None = None,
        stop: Callable[[], bool] | None = None,
        base_pose: tuple[float, float, float] | None = None,
    ) -> float:
        """Move the grip site to ``pos`` (world) with orientation ``R``; returns the residual (m).

        The target moves from the grip's pose now towards the goal at ``speed`` m/s, and the OSC
        tracks it; ``roll`` (m along the heading from where the base stands at the call) is driven
        by the base at the same time, ``torso`` by the torso controller. Stops within ``tol``, when
        ``stop()`` says so, or after ``max_steps``.
        """
        ac = self.pc(world)["arm"]
        dt = world.env.control_timestep
        speed = float(speed or ac["speed"])
        tol = float(tol or ac["tolerance"])
        max_steps = int(max_steps or ac["max_steps"])
        g0, R0 = self._grip_pose(world)
        bp0, bR0 = self._base_frame(world)
        if roll is not None:
            xy = bp0[:2] + roll * bR0[:2, 0]
            base_pose = (float(xy[0]), float(xy[1]), world.base_pose()[2])
        dist = float(np.linalg.norm(pos - g0))
        rot = float(np.linalg.norm(_axis_angle(R @ R0.T)))
        n_move = max(1, int(math.ceil(max(dist / speed, rot / ac["turn_speed"]) / dt)))
        dR = _axis_angle(R @ R0.T)
        err = dist
        for k in range(max_steps):
            t = min(1.0, (k + 1) / n_move)
            p_t = g0 + t * (pos - g0)
            R_t = _rot_vec(t * dR) @ R0
            base = None
            if base_pose is not None:
                bc = self.pc(world)["base"]
                x, y, yaw = world.base_pose()
                e = _rz(-yaw)[:2, :2] @ np.array([base_pose[0] - x, base_pose[1] - y])
                w = float(np.clip(bc["kp_yaw"] * _wrap(base_pose[2] - yaw), -bc["max_turn"], bc["max_turn"]))
                base = np.array([*np.clip(bc["kp"] * e, -bc["arm_speed"], bc["arm_speed"]), w])
            self.step(world, arm=self._arm_action(world, p_t, R_t), torso=torso, base=base)
            err = float(np.linalg.norm(pos - self._grip_pose(world)[0]))
            if stop is not None and stop():
                break
            if t >= 1.0 and err < tol:
                break
        return err

    def move_joints(
        self,
        world: World,
        q: np.ndarray,
        torso: float | None = None,
        roll: float | None = None,
        speed: float | None = None,
        stop: Callable[[], bool] | None = None,
    ) -> float:
        """Track a joint-space path to the arm posture ``q`` (an IK solution), base roll and torso alongside."""
        ac = self.pc(world)["arm"]
        q0 = world.d.qpos[world._arm_qadr].copy()
        speed = float(speed or ac["joint_speed"])
        n = max(2, int(math.ceil(float(np.max(np.abs(q - q0))) / speed / world.env.control_timestep)))
        bp0, bR0 = self._base_frame(world)
        xy = bp0[:2] + (roll or 0.0) * bR0[:2, 0]
        yaw = world.base_pose()[2]
        bc = self.pc(world)["base"]
        settle, settle_max = int(ac["joint_settle_steps"]), int(ac.get("joint_settle_max", ac["joint_settle_steps"]))
        tol = float(ac.get("joint_settle_tol", 0.0))
        for k in range(n + max(settle, settle_max)):
            if k >= n + settle and float(np.max(np.abs(world.d.qpos[world._arm_qadr] - q))) <= tol:
                break  # settled on the posture (the PD lags the moving reference by kd/kp)
            t = min(1.0, (k + 1) / n)
            x, y, yw = world.base_pose()
            e = _rz(-yw)[:2, :2] @ (xy - np.array([x, y]))
            w = float(np.clip(bc["kp_yaw"] * _wrap(yaw - yw), -bc["max_turn"], bc["max_turn"]))
            base = np.array([*np.clip(bc["kp"] * e, -bc["arm_speed"], bc["arm_speed"]), w])
            self.step(world, arm=np.zeros(6), torso=torso, base=base, arm_q=q0 + t * (q - q0))
            if stop is not None and stop():
                break
        return float(np.max(np.abs(world.d.qpos[world._arm_qadr] - q)))

    def _plan(
        self,
        world: World,
        point: np.ndarray,
        axis: np.ndarray | None,
        label: str,
        roll: bool = True,
        fingers: np.ndarray | None = None,
        seed: np.ndarray | None = None,
    ):
        """Kinematic IK check of a reach from the robot's pose now: (roll, torso, arm q, grip R) or raise.

        ``fingers``: turn the last wrist joint (about the approach axis) so the fingers close along it.
        ``seed``: start the solve from these arm joints instead of the arm's own.
        """
        m, d = world.m, world.d
        q0 = d.qpos.copy()
        if seed is not None:
            d.qpos[world._arm_qadr] = seed
            mujoco.mj_kinematics(m, d)
        r = world.arm.solve(point, axis, roll=roll_range(world) if roll else (0.0, 0.0), label=label)
        sid = self._ctx(world)["site"]
        if fingers is not None:
            j7 = world._arm_qadr[6]
            lo, hi = m.jnt_range[m.joint("robot0_joint7").id]

            def misalign() -> float:
                return abs(float(d.site_xmat[sid].reshape(3, 3)[:, 0] @ fingers))

            X = d.site_xmat[sid].reshape(3, 3)
            u = fingers - (fingers @ X[:, 2]) * X[:, 2]
            ang = math.atan2(float(np.cross(X[:, 0], u) @ X[:, 2]), float(X[:, 0] @ u))
            base_q = float(d.qpos[j7])
            best, score = base_q, misalign()
            for cand in (ang, -ang, ang - math.pi, ang + math.pi, -ang - math.pi, -ang + math.pi):
                if lo <= base_q + cand <= hi:
                    d.qpos[j7] = base_q + cand
                    mujoco.mj_kinematics(m, d)
                    if misalign() > score + 1e-6:
                        best, score = base_q + cand, misalign()
            d.qpos[j7] = best
            mujoco.mj_kinematics(m, d)
            r.q[-1] = best
        R = d.site_xmat[sid].reshape(3, 3).copy()
        d.qpos[:] = q0
        mujoco.mj_kinematics(m, d)
        world.reach_trace.append(r)
        if not r.ok(world.arm.tolerance):
            raise Failure("TargetOutOfRange", f"the arm cannot reach {label} ({r.residual:.2f} m short)")
        return float(r.q[0]), float(r.q[1]), r.q[2:].copy(), R

    def _posture(self, world: World, q_arm: np.ndarray | None) -> None:
        osc = self._ctx(world)["osc"]
        if not hasattr(osc, "_beast_initial_joint"):
            osc._beast_initial_joint = np.array(osc.initial_joint, dtype=float)
        osc.initial_joint = osc._beast_initial_joint if q_arm is None else np.asarray(q_arm, dtype=float)

    def go_carry(self, world: World, home_xy: np.ndarray | None = None) -> None:
        """Back to the carry pose (base frame), torso down; the held object keeps its grasp orientation."""
        if self._level_hold(world):  # the carry posture points the hand down: it would lay the object on its side
            self._level_carry(world)
            return
        ctx = self._ctx(world)
        lp, lR = ctx["carry"]
        hold_R = getattr(world, "_physics_hold_R", None)
        bp, bR = self._base_frame(world)
        roll = None
        if home_xy is not None:
            roll = float(bR[:2, 0] @ (home_xy - bp[:2]))
        self._posture(world, None)
        g, _ = self._grip_pose(world)
        up = g + np.array([0.0, 0.0, 0.0])
        up[2] = max(g[2], (bp + bR @ lp)[2])
        R = bR @ (hold_R if hold_R is not None else lR)
        if up[2] > g[2] + 0.01:
            self.move_grip(world, up, R, max_steps=self.pc(world)["arm"]["max_steps"] // 2)
        bp, bR = self._base_frame(world)
        self.move_grip(world, bp + bR @ lp, R, torso=0.0, roll=roll)
        # then the carry posture itself, in joint space: every reach starts from the same arm posture
        carry_q = np.asarray(world.cfg["robot"]["arm_carry_qpos"], dtype=float)
        if float(np.max(np.abs(world.d.qpos[world._arm_qadr] - carry_q))) > 0.05:
            self.move_joints(world, carry_q, torso=0.0)
            if world.held is not None:
                _, bR = self._base_frame(world)
                world._physics_hold_R = bR.T @ self._grip_pose(world)[1]
        self.hold(world, 2)

    def _level_carry(self, world: World) -> None:
        """Carry an object taken from the side with the hand level, so that it stays upright.

        The carry posture points the hand down (the object would lie on its side), and the wrist holds
        the hand level only high up: the grip goes to ``grasp.side_carry`` (base frame), straight up first
        (out in front of the board it came from under), then in, along joint paths; the hand ends within
        about 10 degrees of level.
        """
        gc = self.pc(world)["grasp"]
        bp, bR = self._base_frame(world)
        g, R = self._grip_pose(world)
        point = bp + bR @ np.asarray(gc["side_carry"], dtype=float)
        up = np.array([g[0], g[1], max(g[2], point[2])])
        speed = self.pc(world)["arm"]["joint_approach_speed"]
        forward = np.array([bR[0, 0], bR[1, 0], 0.0])
        if up[2] > g[2] + 0.01:
            self._joint_reach(world, up, R[:, 2], f"the {world.held} raised", roll=False, speed=speed, fingers=R[:, 0])
        level = np.asarray(world.cfg["robot"]["arm_level_qpos"], dtype=float)  # the solve from the arm's own
        # joints ends at the wrist's limit with the hand pointing half down
        self._joint_reach(world, point, forward, f"the {world.held} carried", roll=False, fingers=R[:, 0], seed=level)
        _, bR = self._base_frame(world)
        world._physics_hold_R = bR.T @ self._grip_pose(world)[1]
        self.hold(world, 2)

    # -- contacts ----------------------------------------------------------------------------
    def _pad_contacts(self, world: World, bodies: set[int]) -> tuple[bool, bool]:
        """Whether each finger pad touches a geom of one of ``bodies`` (root-body subtrees)."""
        m, d = world.m, world.d
        pads = self._ctx(world)["pads"]
        hit = [False, False]
        for i in range(d.ncon):
            c = d.contact[i]
            for k, pad in enumerate(pads):
                other = c.geom2 if c.geom1 == pad else c.geom1 if c.geom2 == pad else -1
                if other >= 0 and self._root_in(m, int(m.geom_bodyid[other]), bodies):
                    hit[k] = True
        return hit[0], hit[1]

    @staticmethod
    def _root_in(m: mujoco.MjModel, b: int, bodies: set[int]) -> bool:
        while b > 0:
            if b in bodies:
                return True
            b = int(m.body_parentid[b])
        return False

    def _touches(self, world: World, bodies: set[int]) -> bool:
        """Whether anything but the robot itself touches ``bodies``: a held object against the
        forearm (a cup held from the side, set down near the base) is not the surface under it."""
        m, d = world.m, world.d
        robot = self._ctx(world)["robot_bodies"]
        for i in range(d.ncon):
            c = d.contact[i]
            b1, b2 = int(m.geom_bodyid[c.geom1]), int(m.geom_bodyid[c.geom2])
            for a, b in ((b1, b2), (b2, b1)):
                if self._root_in(m, a, bodies) and not self._root_in(m, b, bodies):
                    if b in robot:
                        continue
                    return True
        return False

    def _finger_opening(self, world: World) -> float:
        q = world.d.qpos[world._finger_qadr]
        return float(q[0] - q[1])

    def _gripper(self, world: World, close: bool, n: int | None = None) -> None:
        self._squeeze(world)
        self._grip = 1.0 if close else -1.0
        self.hold(world, int(n or self.pc(world)["grasp"]["close_steps"]))

    def _squeeze(self, world: World) -> None:
        """Drive closing fingers ``grasp.squeeze`` past their closed stop (their open end unchanged).

        The fingers are position servos (1000 N/m, 20 N at most) whose closed target is the joint's
        stop, so a 6 mm ring wall was held with about 3 N a finger and a bowl, pinched at one wall,
        tilted out of the fingers in the probe lift. The target past the stop squeezes with
        1000 N/m x (squeeze + the finger's gap) instead; with nothing between them the fingers rest
        on their joint stops. Computed from the joints' ranges, so it can be applied any number of times.
        """
        ctx = self._ctx(world)
        m, robot = world.m, ctx["robot"]
        s = float(self.pc(world)["grasp"].get("squeeze", 0.0))
        acts = np.asarray(robot._ref_actuators_indexes_dict["right_gripper"])
        lo, hi = [], []
        for a in acts:
            jlo, jhi = m.jnt_range[m.actuator_trnid[a, 0]]
            lo.append(jlo - s if abs(jlo) < abs(jhi) else jlo)
            hi.append(jhi + s if abs(jhi) <= abs(jlo) else jhi)
        m.actuator_ctrlrange[acts] = np.stack([lo, hi], axis=-1)
        ctrl = robot.part_controllers["right_gripper"]
        ctrl.actuator_min, ctrl.actuator_max = np.array(lo), np.array(hi)

    # -- weld assist -------------------------------------------------------------------------
    def _weld(self, world: World, body: int, torque: bool = True) -> None:
        """Switch on the grasp weld of ``body`` at the relative pose it has to the hand now.

        ``torque=False`` holds only the grasp point (a door or lever turns about it in the hand).
        """
        ctx = self._ctx(world)
        m, d = world.m, world.d
        eq = ctx["welds"].get(body)
        if eq is None:
            return
        e = ctx["eef"]
        p1, R1 = d.xpos[e], d.xmat[e].reshape(3, 3)
        p2, q2 = d.xpos[body], d.xquat[body]
        q1 = d.xquat[e]
        rel_q = np.zeros(4)
        q1inv = np.zeros(4)
        mujoco.mju_negQuat(q1inv, q1)
        mujoco.mju_mulQuat(rel_q, q1inv, q2)
        g = d.site_xpos[ctx["site"]]
        R2 = d.xmat[body].reshape(3, 3)
        m.eq_data[eq, 0:3] = R2.T @ (g - p2)  # anchor: the grip point, on the grasped body
        m.eq_data[eq, 3:6] = R1.T @ (g - p1)  # the same point on the hand
        m.eq_data[eq, 6:10] = rel_q
        m.eq_data[eq, 10] = 1.0 if torque else 0.0
        d.eq_active[eq] = 1
        world._physics_weld = eq

    def _unweld(self, world: World) -> None:
        eq = getattr(world, "_physics_weld", None)
        if eq is not None:
            world.d.eq_active[eq] = 0
        world._physics_weld = None

    def _still_held(self, world: World, message: str) -> None:
        """``ObjectNotPickedUp`` with ``message`` (the assist off, the hand empty) when the held
        object is no longer in the hand."""
        if st.is_holding(world) is None:
            self._unweld(world)
            world.held = None
            raise Failure("ObjectNotPickedUp", message)

    def let_go(self, world: World) -> None:
        """The grasp weld off and the gripper commanded open (``World.held`` and ``set_gripper`` alone
        left the weld on: a thing then set elsewhere kinematically was torn back into the hand)."""
        self._unweld(world)
        self._grip = -1.0
        world._physics_hold_R = None
        super().let_go(world)

    def _open_hand(self, world: World) -> None:
        """Let go of the held object: the assist off, the gripper open, nothing held."""
        self._unweld(world)
        self._gripper(world, close=False)
        world.held = None
        world._physics_hold_R = None

    # -- Motion: base ------------------------------------------------------------------------
    def drive_to(self, world: World, pose: tuple[float, float, float], target: str | None = None) -> None:
        """Drive to ``pose``; for a goto ``target``, a base stopped short of it (blocked by a neighbour
        of a corner fixture) has arrived all the same where the arm reaches :meth:`_goto_aim` from
        where it stands (rolling along its heading as far as it is free): the base that stopped
        0.42 m short of the corner shelf between the cabinet and the open microwave put the milk on
        the shelf from there (Table 4 clean_deliver-001, which had failed on that goto).

        A pose :func:`clear_of_fixtures` stood off the neighbours that the base does not reach (no way
        there over the floor plan, or stalled on the way) gives way to the pose it replaced, driven to
        as before: the trash can's moved pose had no way to it, and the shelf's, with a bowl in hand,
        stalled 0.52 m short, where the pose before had been reached (Table 4 pickup_deliver-008,
        fill_deliver-006 at 332e4b6)."""
        back, self._off_neighbours = self._off_neighbours, None
        try:
            try:
                self._drive(world, pose)
            except Failure:
                if back is None or back[0] != tuple(pose):
                    raise
                self._drive(world, back[1])
        except Failure as f:
            aim = self._goto_aim(world, target) if f.status == "UnsupportedNavigation" else None
            if aim is None:
                raise
            if not self._reaches(world, [(aim, DOWN)], roll=roll_range(world)):
                raise

    def _goto_aim(self, world: World, target: str | None) -> np.ndarray | None:
        """What a goto ``target`` is for, for the arm to reach down to: a movable's top; a fixture's
        surface (a table's, the shelf's board), the middle of its front half, ``grasp.pre_height``
        over it (to put something there). None for other fixtures (they are opened, or taken out of,
        from stances of their own) and for a viewpoint."""
        if target in world.env.movables:
            p = st.object_pos(world, target)
            return np.array([p[0], p[1], p[2] + st.object_extent(world, target).top])
        fx = world.env.fixtures.get(target) if target is not None else None
        if fx is None or "surface" not in fx.site_names:
            return None
        reg = st.site_region(world.m, world.d, fx.name_of("surface"))
        up = float(self.pc(world)["grasp"]["pre_height"])
        return reg.to_world(np.array([reg.half[0] / 2, 0.0, reg.half[2]])) + np.array([0.0, 0.0, up])

    def stand_clear(
        self, world: World, pose: tuple[float, float, float], target: str | None = None
    ) -> tuple[float, float, float]:
        """:func:`clear_sight`: off open leaves, in sight of the fixture's front past them; for a movable
        ``target``, in sight of it and where the arm's IK reaches down to its top, the base standing;
        then :func:`clear_of_fixtures`: off the neighbours of the fixture it goes to (a corner's)."""
        fixture = world.support_fixture(target) if target in world.env.movables else None
        # the fixture the goto is for (a thing's support; none for a viewpoint or a thing on no fixture,
        # on a plate on the floor) and what the arm must reach down to from the pose
        own = fixture if fixture is not None else target if target in world.env.fixtures else None
        aim = self._goto_aim(world, target if fixture is not None else own)
        reaches, band = None, None
        if aim is not None:
            reaches = lambda cand: self._reaches(world, [(aim, DOWN)], cand)  # noqa: E731
            band = float(world.env.fixtures[own].size[0]) / 2
        # clear_sight looks for a thing's top only; a fixture's pose is stood off its leaves as before
        first = clear_sight(world, pose) if fixture is None else clear_sight(world, pose, aim, reaches, band)
        stood = clear_of_fixtures(world, first, own, aim, reaches, band)
        self._off_neighbours = (stood, first) if stood != first else None
        return stood

    def _back_off(self, world: World, away: np.ndarray) -> None:
        """Drive ``base.unstick`` metres along ``away`` (straight, as far as it goes)."""
        x, y, yaw = world.base_pose()
        off = float(self.pc(world)["base"].get("unstick", 0.08))
        self._drive(world, (x + off * away[0], y + off * away[1], yaw), strict=False, plan=False)

    def _away_from_contact(self, world: World, bodies: set[int]) -> np.ndarray | None:
        """The horizontal unit vector away from what the base is pressed against (None: it touches nothing)."""
        m, d = world.m, world.d
        push = np.zeros(2)
        for i in range(d.ncon):
            c = d.contact[i]
            b1, b2 = int(m.geom_bodyid[c.geom1]), int(m.geom_bodyid[c.geom2])
            n = np.asarray(c.frame[:2], dtype=float)  # normal from geom1 to geom2
            if self._root_in(m, b1, bodies) and not self._root_in(m, b2, bodies):
                push -= n
            elif self._root_in(m, b2, bodies) and not self._root_in(m, b1, bodies):
                push += n
        nrm = float(np.linalg.norm(push))
        return None if nrm < 1e-6 else push / nrm

    def _drive(
        self,
        world: World,
        pose: tuple[float, float, float],
        strict: bool = True,
        plan: bool = True,
        path: list | None = None,
    ) -> None:
        """Drive the base to ``pose`` (over ``plan_path``'s way with ``plan``, else straight); ``path``:
        that way already planned from the pose now (planned again if the base first backs off a contact)."""
        self._ctx(world)
        bc = self.pc(world)["base"]
        base = self._ctx(world)["base_bodies"]
        away = self._away_from_contact(world, base) if plan else None
        if away is not None:  # pressed against a fixture where the last drive stopped: off it first
            self._back_off(world, away)
            path = None
        if path is None:
            path = plan_path(world, world.base_pose(), pose) if plan else [pose]
        if path is None:  # boxed in by an open door: the fixtures' floor plan alone (the leaf may be pushed)
            path = plan_path(world, world.base_pose(), pose, doors=False)
        if path is None:
            if not strict:
                return
            raise Failure("UnsupportedNavigation", "no collision-free way there over the floor plan")
        ctx = self._ctx(world)
        lp, _ = ctx["carry"]
        hold_R = getattr(world, "_physics_hold_R", None)
        lR = hold_R if hold_R is not None else ctx["carry"][1]
        vmax, wmax = float(bc["max_speed"]), float(bc["max_turn"])
        # backs off a contact it stalled on and plans again up to ``base.unstick_tries`` times (none unplanned)
        tries = int(bc.get("unstick_tries", 1))
        steps, stalled, blocked, unstuck = 0, [], False, 0 if plan else tries
        # once the hand is at the carry pose, its joints are held (joint PD, as ``_track_base``): the
        # OSC tracks it through per-step deltas and lags a turning base (the hand swung 0.23 m out to
        # the side in a 3 rad turn and shut the microwave's door: bench_pickup --onto microwave seed 1)
        within = bc.get("hold_arm_within")
        q_hold = None
        i = 0
        while i < len(path):
            wp = path[i]
            last = i == len(path) - 1
            tol = bc["tolerance"] if last else bc["waypoint_tolerance"]
            best, since, replan = np.inf, 0, False
            while steps < bc["max_steps"]:
                x, y, yaw = world.base_pose()
                e = _rz(-yaw)[:2, :2] @ np.array([wp[0] - x, wp[1] - y])
                eyaw = _wrap(wp[2] - yaw)
                if np.linalg.norm(e) < tol and (not last or abs(eyaw) < bc["yaw_tolerance"]):
                    break
                score = float(np.linalg.norm(e) + 0.3 * abs(eyaw))
                best, since = (score, 0) if score < best - 0.005 else (best, since + 1)
                if since > bc["stall_steps"]:  # pushing against something: no progress
                    stalled.append(i + 1)
                    # the contact that stopped it; it is gone once the base stops pushing
                    touching = self._touches(world, base)
                    far = math.hypot(pose[0] - x, pose[1] - y) > bc["blocked_tolerance"]
                    blocked = last and touching
                    away = self._away_from_contact(world, base) if touching and far and unstuck < tries else None
                    if away is not None:  # caught on a fixture the floor plan let it pass: off it, plan again
                        self._back_off(world, away)
                        again = plan_path(world, world.base_pose(), pose)
                        unstuck, replan = unstuck + 1, again is not None
                        if replan:
                            path, i = again, 0
                    break
                v = bc["kp"] * e
                nv = np.linalg.norm(v)
                if nv > vmax:
                    v *= vmax / nv
                w = float(np.clip(bc["kp_yaw"] * eyaw, -wmax, wmax))
                bp, bR = self._base_frame(world)
                if q_hold is None and within is not None and self._near_pose(world, bp + bR @ lp, bR @ lR, within):
                    q_hold = world.d.qpos[world._arm_qadr].copy()
                arm = self._arm_action(world, bp + bR @ lp, bR @ lR)
                self.step(world, arm=arm, base=np.array([v[0], v[1], w]), arm_q=q_hold)
                steps += 1
            if not replan:
                i += 1
        self.hold(world, bc["stop_steps"])
        x, y, yaw = world.base_pose()
        miss = math.hypot(pose[0] - x, pose[1] - y)
        turn = abs(_wrap(pose[2] - yaw))
        if miss <= bc["tolerance"] * 1.5 and turn <= bc["yaw_tolerance"] * 1.5:
            return
        if (
            miss <= bc["blocked_tolerance"]
            and turn <= 3 * bc["yaw_tolerance"]
            and (blocked or self._touches(world, base))
        ):
            return  # against the fixture it drove to (or its neighbour): as close as the base gets
        if not strict:
            return
        why = (
            f"out of control steps ({steps})"
            if steps >= bc["max_steps"]
            else f"no progress at waypoint {', '.join(map(str, stalled))} of {len(path)}"
            if stalled
            else "off the pose"
        )
        raise Failure("UnsupportedNavigation", f"the base stopped {miss:.2f} m short (blocked on the way: {why})")

    # -- Motion: grasping --------------------------------------------------------------------
    def _grasp_target(self, world: World, obj: str) -> tuple[np.ndarray, np.ndarray]:
        """Grip point and finger direction for a top-down grasp of ``obj``."""
        gc = self.pc(world)["grasp"]
        p = st.object_pos(world, obj)
        e = st.object_extent(world, obj)
        x, y, yaw = world.base_pose()
        sym = instance_symbol(obj)
        top = p[2] + e.top
        if sym in gc.get("top_of_geoms", []):
            # robosuite's top_site is 4.5 cm under the cereal box's top: the grip, aimed 1.2 cm under the
            # site, went 5.7 cm down the 3 cm box, the finger links met its top edges, stopped the hand
            # 3 cm over the aim and held the pads 4.2 cm apart (slipped twice, then knocked over and "too
            # wide": Table 4 pickup_deliver-017). The collision geometry's top instead
            top = float(self._corners(world, obj)[:, 2].max())
        foot = world.cfg["objects"].get(sym, {}).get("foot_h", 0.0) if sym == "cup" else 0.0
        if foot:  # across the foot's diameter, at its middle height (the cup hangs below it)
            scale = e.radius / float(world.cfg["objects"]["cup"]["r"])
            radial = np.array([x - p[0], y - p[1], 0.0])
            radial /= max(float(np.linalg.norm(radial)), 1e-9)
            return np.array([p[0], p[1], top - foot * scale / 2]), radial
        if sym in RINGS:
            wall = self._wall_radius(world, obj, e)
            body = world.env.movable_body_ids[obj]
            # the wall nearest the robot whose pinch keeps the 0.2 m hand off the rims and walls around
            # (a tape near a sink's front rim: the hand stopped on the rim 11 cm above it)
            faces = self._ring_faces(world, obj, np.array([x - p[0], y - p[1], 0.0]))
            z = top - min(gc["depth"], 0.6 * e.height)
            points = [np.array([*(p + f * wall)[:2], z]) for f in faces]
            k = next(
                (i for i, (q, f) in enumerate(zip(points, faces, strict=True)) if self._hand_clear(world, q, f, body)),
                0,
            )
            return points[k], faces[k]
        # the narrow horizontal side of the collision geoms' boxes
        pts = self._corners(world, obj)
        sides = sorted(
            (float(np.ptp(pts @ u)), k, u)
            for k, u in enumerate(
                np.array([math.cos(a), math.sin(a), 0.0]) for a in np.linspace(0, math.pi, 12, endpoint=False)
            )
        )
        width, _, best = sides[0]
        if width > gc["max_width"]:
            raise Failure("ObjectNotPickedUp", f"the {obj} is too wide for the gripper ({width:.2f} m)")
        centre = (pts.max(0) + pts.min(0)) / 2
        depth = float(gc.get("depth_of", {}).get(sym, gc["depth"]))
        point = np.array([centre[0], centre[1], top - min(depth, 0.5 * e.height)])
        if sym in gc.get("equator", []):
            # a ball is pinched at its equator: flat pads above it touch it with their lower edges and
            # squeeze it down out of the fingers (an apple rose 17 of 30 mm in the probe lift: seed 81)
            point[2] = min(point[2], float(p[2]))
        point[2] = max(point[2], p[2] + e.bottom + gc["floor_clearance"])
        # of the sides about as narrow (a round fruit's), one where the 0.2 m hand clears what stands
        # around: the narrowest closed a finger on the rim of a cup beside a lemon (seed 56)
        body = world.env.movable_body_ids[obj]
        best = next(
            (
                u
                for w, _, u in sides
                if w <= min(width + gc["width_slack"], gc["max_width"])
                and self._hand_clear(world, point, u, body, fingers=True)
            ),
            best,
        )
        return point, best

    @staticmethod
    def _wall_radius(world: World, obj: str, e: st.Extent) -> float:
        """How far a ring's wall (its centre line) is from its axis: a mug's body, not its handle; a
        tape's band taken as 1.2 cm thick."""
        sym = instance_symbol(obj)
        t = float(world.cfg["objects"][sym].get("t", 0.012)) if sym != "tape" else 0.012
        r = e.radius if sym != "mug" else float(world.cfg["objects"]["mug"]["r"])
        return r - t / 2

    @staticmethod
    def _corners(world: World, obj: str) -> np.ndarray:
        """The corners (world) of the bounding boxes of ``obj``'s collision geoms, one row each.

        A sphere gives points on its surface instead (16 around, top and bottom), a mesh its vertices:
        a turned box is up to 1.4 times as wide, and an apple (0.07 across) seemed too wide for the
        open fingers.
        """
        m, d = world.m, world.d
        pts = []
        for g in world.contact_geoms[obj]:
            if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE:
                r = float(m.geom_size[g, 0])
                pts.extend(d.geom_xpos[g] + r * _SPHERE_DIRS)
                continue
            if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH:  # its vertices (in the geom's frame)
                k = int(m.geom_dataid[g])
                v = m.mesh_vert[m.mesh_vertadr[k] : m.mesh_vertadr[k] + m.mesh_vertnum[k]]
                pts.extend(d.geom_xpos[g] + v @ d.geom_xmat[g].reshape(3, 3).T)
                continue
            c, h = m.geom_aabb[g, :3], m.geom_aabb[g, 3:]
            R = d.geom_xmat[g].reshape(3, 3)
            for sgn in np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).T.reshape(-1, 3):
                pts.append(d.geom_xpos[g] + R @ (c + sgn * h))
        return np.array(pts)

    @staticmethod
    def _ring_faces(world: World, obj: str, towards: np.ndarray) -> list[np.ndarray]:
        """The outward normals of the ring's flat wall panels, the one nearest the direction ``towards`` first.

        A ring's wall is ``n`` flat boxes (sim.objects._ring: 8 for tape, 10 otherwise), box ``i``
        centred at angle 2 pi i / n in the object's frame. Pinching along that panel's normal puts
        both pads flat on its faces; along the bare direction to the robot they met it up to
        180/n degrees askew, on an edge or across a seam, and the wall slipped out in the probe lift.
        A mug's panel 0 carries its handle, so it is never taken.
        """
        sym = instance_symbol(obj)
        n = 8 if sym == "tape" else 10
        Rb = world.d.xmat[world.env.movable_body_ids[obj]].reshape(3, 3)
        yaw = math.atan2(Rb[1, 0], Rb[0, 0])
        step = 2 * math.pi / n
        rel = _wrap(math.atan2(towards[1], towards[0]) - yaw) / step
        ks = sorted(range(n), key=lambda k: (abs(_wrap((k - rel) * step)), k))
        return [
            np.array([math.cos(yaw + step * k), math.sin(yaw + step * k), 0.0])
            for k in ks
            if not (sym == "mug" and k == 0)
        ]

    def _posture_hits(
        self,
        world: World,
        point: np.ndarray,
        axis: np.ndarray,
        label: str,
        fingers: np.ndarray | None,
        pose: tuple[float, float, float] | None = None,
        roll: bool = True,
        ignore: set[int] | None = None,
    ) -> bool:
        """Whether the arm, posed by the IK for ``point`` (base roll and torso too; from the base at
        ``pose``, default where it is), touches anything but the robot and the ``ignore`` bodies' subtrees
        (the fixture it is meant to touch); True when the IK does not reach it. Kinematic; the state is
        put back."""
        m, d = world.m, world.d
        q0 = d.qpos.copy()
        ctx = self._ctx(world)
        robot, base = ctx["robot_bodies"], ctx["base_bodies"]
        ignore = set(ignore or ())
        if world.held is not None:  # in the hand
            ignore.add(int(world.env.movable_body_ids[world.held]))
        try:
            if pose is not None:
                world.set_base_pose(*pose)
            try:
                r, torso, q_arm, _ = self._plan(world, point, axis, label, roll=roll, fingers=fingers)
            except Failure:
                return True
            yaw = float(d.qpos[world.arm.base_qadr[2]])  # as the IK rolls the base: in its parent frame
            d.qpos[world.arm.base_qadr[:2]] += r * np.array([math.cos(yaw), math.sin(yaw)])
            d.qpos[world.arm.qadr] = np.concatenate([[torso], q_arm])
            mujoco.mj_fwdPosition(m, d)
            for i in range(d.ncon):
                b1, b2 = int(m.geom_bodyid[d.contact[i].geom1]), int(m.geom_bodyid[d.contact[i].geom2])
                for a, b in ((b1, b2), (b2, b1)):
                    if a in robot and a not in base and b not in robot and not self._root_in(m, b, ignore):
                        return True
            return False
        finally:
            d.qpos[:] = q0
            mujoco.mj_fwdPosition(m, d)

    def _stance_spots(self, world: World, fixture: str, aim: np.ndarray) -> list[tuple[float, float]]:
        """Base positions within ``articulation.reach_stance`` of ``world.approach_pose(fixture)`` (a 5 cm
        grid), best first: about as far from ``aim`` as the approach pose is, and near that pose. (A
        stance at the edge of the reach, 0.93 m off the lever, took it but the hand could not follow its
        arc, or the base stopping 2 cm short of the stance left the handle 3 cm out of reach.)"""
        home = world.approach_pose(fixture)
        far = float(self.pc(world)["articulation"]["reach_stance"])
        c, s_ = math.cos(home[2]), math.sin(home[2])
        grid = np.arange(-far, far + 1e-9, 0.05)
        usual = math.dist(home[:2], aim[:2])  # the approach pose's distance to it: in comfortable reach
        return sorted(
            (
                (float(home[0] - b * c - q * s_), float(home[1] - b * s_ + q * c))
                for b in grid
                for q in grid
                if math.hypot(b, q) <= far
            ),
            key=lambda xy: abs(math.dist(xy, aim[:2]) - usual) + 0.5 * math.dist(xy, home[:2]),
        )

    def _press_stance(self, world: World, fixture: str, joint: str, site: str) -> bool:
        """Drive to the pose nearest ``world.approach_pose(fixture)`` (within ``articulation.reach_stance``,
        about as far from the switch at ``site`` as that pose is), facing it, whose footprint is clear
        and from where the IK reaches the switch and the point in front of it with the base standing,
        the arm posed there touching nothing but the fixture (seed 29: link 5 on the top of the time
        machine beside the colour changer, the fingertip 11 cm short of the green button), and facing
        along the button's travel within ``toggle.stance_angle`` (from a pose that only missed the
        neighbour, 40 degrees off, the tilted hand met the panel beside the button). False when there
        is none."""
        travel = world.d.xaxis[world.m.joint(joint).id].copy()  # the button is pushed along its slide
        return self._switch_stance(world, fixture, world.d.site(site).xpos.copy(), site, travel)

    def _switch_stance(
        self,
        world: World,
        fixture: str,
        target: np.ndarray,
        label: str,
        travel: np.ndarray | None = None,
        past: float = 0.0,
    ) -> bool:
        """``_press_stance`` for a switch at ``target`` (``travel``: along which it is pushed; None: no
        such constraint, as for the lamp's pole), the IK also reaching ``past`` m beyond it."""
        tc = self.pc(world)["toggle"]
        spots = self._stance_spots(world, fixture, target)
        doors = door_segments(world)
        own = {int(world.env.fixture_body_ids[fixture])}
        cos_max = math.cos(math.radians(float(tc["stance_angle"])))
        for x, y in spots:
            yaw = math.atan2(target[1] - y, target[0] - x)
            if travel is not None and math.cos(yaw) * travel[0] + math.sin(yaw) * travel[1] < cos_max:
                continue
            if footprint_check(world, yaw, doors)(x, y) is not None or footprint_overlap(world, x, y, yaw) > 0:
                continue
            f = np.array([math.cos(yaw), math.sin(yaw), 0.0])
            pre = target - f * tc["pre_distance"]
            pose = (float(x), float(y), float(yaw))
            if self._reaches(world, [(pre, f), (target + f * past, f)], pose) and not self._posture_hits(
                world, target, f, label, None, pose=pose, roll=False, ignore=own
            ):
                self._go(world, pose)
                return True
        return False

    def _hand_clear(self, world: World, point: np.ndarray, u: np.ndarray, body: int, fingers: bool = False) -> bool:
        """Whether a hand pointing down, its grip at ``point`` and its fingers closing along ``u``, is
        clear of the fixtures around: rays straight down at the hand's two ends (``grasp.hand_half``
        along ``u``) and at its front and back find no surface between ``grasp.hand_clearance`` and
        ``grasp.hand_height`` above the grip (a sink's rim, a wall beside the object, a board above).
        ``fingers``: rays over the hand's whole footprint (5 along ``u`` by 3 across) and at the open
        fingertips (``grasp.finger_reach`` along ``u``, 2 cm either side), which reach down to the grip:
        a cup's rim beside a lemon was between the five rays, under the palm (seed 56)."""
        gc = self.pc(world)["grasp"]
        v = np.cross(np.array([0.0, 0.0, 1.0]), u)
        grid = [a * u * gc["hand_half"] + b * v * 0.04 for a in (-1, -0.5, 0, 0.5, 1) for b in (-1, 0, 1)]
        tips = [t * u * gc["finger_reach"] + w * v * 0.02 for t in (1, -1) for w in (-1, 0, 1)]
        offsets = [*grid, *tips] if fingers else [u * gc["hand_half"], -u * gc["hand_half"], v * 0.04, -v * 0.04]
        for off in offsets:
            start = np.array(point, dtype=float) + off
            start[2] = point[2] + gc["hand_height"]
            z = self._surface_z(world, start, False, body)
            if z is not None and z >= point[2] + gc["hand_clearance"]:
                return False
        # ... nor inside a fixture's panel there: a ray that starts in a wall taller than the hand (a
        # shelf's back, a can 7.5 cm in front of it) finds no surface, and the hand met the panel (seed 60)
        heights = np.linspace(gc["hand_clearance"], gc["hand_height"], 4)
        pts = np.array(
            [[*(np.asarray(point, dtype=float) + off)[:2], point[2] + h] for off in offsets for h in heights]
        )
        return not self._in_fixture_box(world, pts)

    def _in_fixture_box(self, world: World, pts: np.ndarray) -> bool:
        """Whether any of the points (world, one a row) lies inside a fixture's collision box."""
        m, d = world.m, world.d
        for g in self._ctx(world)["fixture_boxes"]:
            local = (pts - d.geom_xpos[g]) @ d.geom_xmat[g].reshape(3, 3)
            if np.any(np.all(np.abs(local) < m.geom_size[g], axis=1)):
                return True
        return False

    def _front_entry(self, world: World, obj: str, point: np.ndarray) -> np.ndarray | None:
        """For an object under an overhang (a shelf level; inside a cabinet or fridge: ``grasp.front_entry``):
        ``point`` moved out in front of the fixture at its own height, where the hand goes first and
        comes back to. A joint path straight from the carry pose swept the hand through the shelf's
        top board (link 7 on ``shelf_main``: the arm stopped 0.9 rad off its posture)."""
        loc = st.location_of(world, obj)
        if loc is None or loc[1] not in self.pc(world)["grasp"].get("front_entry", []):
            return None
        reg = st.fixture_region(world, loc[1])
        return None if reg is None else self._in_front(world, reg, point)

    def _entry_along(self, world: World, reg: st.Region, point: np.ndarray, inward: np.ndarray) -> np.ndarray:
        """Where a hand coming in along ``inward`` (level) to ``point`` starts: as :meth:`_in_front` (out
        past the region's open face, at the point's height), on the line in for a turned approach."""
        if self._straight_in(reg, inward):
            return self._in_front(world, reg, point)
        out = float(reg.half[0] + self.pc(world)["place"]["entry_out"] - reg.local(point)[0])
        return point - inward * out / max(float(self._inward(reg)[0] @ inward), 1e-3)

    @classmethod
    def _straight_in(cls, reg: st.Region, inward: np.ndarray) -> bool:
        """Whether ``inward`` is the region's own inward normal (a hand not turned)."""
        return float(cls._inward(reg)[0] @ inward) > 1.0 - 1e-9

    def _in_front(self, world: World, reg: st.Region, point: np.ndarray) -> np.ndarray:
        """``point`` moved out to ``place.entry_out`` in front of the region's open face, at its height."""
        local = reg.local(point)
        return reg.to_world(np.array([reg.half[0] + self.pc(world)["place"]["entry_out"], local[1], local[2]]))

    def _back_out(self, world: World, entry: np.ndarray | None, R: np.ndarray) -> None:
        """From under the overhang back out to the entry's spot in front, at the hand's height now."""
        if entry is None:
            return
        g, _ = self._grip_pose(world)
        self.move_grip(world, np.array([entry[0], entry[1], g[2]]), R)

    def _align(self, world: World, u: np.ndarray) -> np.ndarray:
        """``down_grip(u)`` or ``down_grip(-u)``, whichever is nearer the gripper's yaw now."""
        _, R = self._grip_pose(world)
        return down_grip(u) if float(R[:, 0] @ u) >= 0 else down_grip(-u)

    def _joint_reach(
        self,
        world: World,
        point: np.ndarray,
        axis: np.ndarray | None,
        label: str,
        roll: bool = True,
        speed: float | None = None,
        stop: Callable[[], bool] | None = None,
        fingers: np.ndarray | None = None,
        seed: np.ndarray | None = None,
    ) -> tuple[float, np.ndarray]:
        """IK from the pose now (or ``seed``), then a joint-space path there; returns (torso, grip orientation)."""
        r, torso, q, R = self._plan(world, point, axis, label, roll=roll, fingers=fingers, seed=seed)
        self.move_joints(world, q, torso=torso, roll=r if roll else None, speed=speed, stop=stop)
        return torso, R

    def _take(
        self,
        world: World,
        bodies: set[int],
        point: np.ndarray,
        R: np.ndarray,
        label: str,
        pre: np.ndarray,
        axis: np.ndarray | None = None,
        joint: bool = False,
        finish: bool = False,
        roll: bool = True,
    ) -> bool:
        """Open, go to ``pre`` then ``point``, close; True when both pads touch ``bodies`` and the hand is stopped.

        With ``axis`` (a sideways approach: handles) both legs are joint-space paths to IK postures;
        top-down, they are too with ``joint``, else the OSC moves the grip with orientation ``R``.
        ``finish`` (a drawer's knob): the last leg may roll the base too, and the OSC makes up what the
        base left short. ``roll=False``: the sideways approach's first leg keeps the base where it stands.
        """
        gc = self.pc(world)["grasp"]
        self._grip = -1.0
        if axis is not None:
            u = R[:, 0]
            self._joint_reach(world, pre, axis, f"before {label}", fingers=u, roll=roll)
            speed = self.pc(world)["arm"]["joint_approach_speed"]
            self._joint_reach(world, point, axis, label, roll=finish, speed=speed, fingers=u)
            g, Rg = self._grip_pose(world)
            if finish and float(np.linalg.norm(g - point)) > gc["handle_tolerance"]:
                # the base stops a little short of the roll the IK asked for (1 to 2 cm, along the
                # approach: the pads then closed in front of a drawer's knob); the OSC makes it up
                self.move_grip(world, point, Rg, speed=gc["approach_speed"])
        elif joint:
            # both legs as joint-space paths to IK postures with the fingers as R has them: the OSC sags
            # and swerves with the arm stretched far out (12 cm off above a counter's back corner)
            speed = self.pc(world)["arm"]["joint_approach_speed"]
            self._joint_reach(world, pre, DOWN, f"above the {label}", fingers=R[:, 0])
            self._joint_reach(world, point, DOWN, label, roll=False, speed=speed, fingers=R[:, 0])
        else:
            self.move_grip(world, pre, R, torso=self._torso_goal, roll=self._roll_goal)
            self.move_grip(world, point, R, speed=gc["approach_speed"], torso=self._torso_goal)
        if axis is None:  # from above: the hand must have come down to the object to close on it
            short = float(np.linalg.norm(self._grip_pose(world)[0] - point))
            if short > gc["stop_short"]:
                raise StoppedShort("TargetOutOfRange", f"the hand stopped {short:.2f} m short of the {label}")
        self._gripper(world, close=True)
        a, b = self._pad_contacts(world, bodies)
        return a and b and self._finger_opening(world) > gc["min_opening"]

    def grasp(self, world: World, obj: str) -> None:
        """Top-down grasp with a probe lift on friction alone, ``grasp.attempts`` tries (each re-aimed
        at where the object is now), then the weld assist and the lift to the carry pose."""
        self._unweld(world)
        gc = self.pc(world)["grasp"]
        home = np.array(world.base_pose()[:2])
        body = world.env.movable_body_ids[obj]
        attempts = max(1, int(gc.get("attempts", 1)))
        side = self._side_target(world, obj, body)
        self.grasp_kind = "side" if side is not None else "top"
        if side is not None:  # under a board too low for a hand pointing down: from the side
            point, inward, u, reg, pitch, hover = side
            entry = self._entry_along(world, reg, point + np.array([0.0, 0.0, hover]), inward)
            self._side_grasp(world, obj, body, point, inward, u, entry, attempts, home, pitch, hover)
            return
        for k in range(attempts):
            try:
                R, joint = self._grasp_once(world, obj, body)
            except Failure as f:
                # a first try's plan failed before the arm moved: its status as it is; a hand that
                # stopped short is out (over or under a board) and backs out to the carry pose first
                if not k and not isinstance(f, StoppedShort):
                    raise
                self._back_out(world, self._entry_point, self._grip_pose(world)[1])
                self.go_carry(world, home)
                if not k:
                    raise
                # the retry cannot be planned or stopped short (the slip moved it, or the arm is where
                # the first try left it): report the slip
                raise Failure("ObjectNotPickedUp", f"the grasp of the {obj} {SLIPPED} (no two-finger hold)") from None
            if joint is not None:
                break
            self._gripper(world, close=False)
            g, _ = self._grip_pose(world)
            self.move_grip(world, g + np.array([0.0, 0.0, gc["pre_height"]]), R)
        else:
            self._back_out(world, self._entry_point, R)
            self.go_carry(world, home)
            raise Failure("ObjectNotPickedUp", f"the grasp of the {obj} {SLIPPED} (no two-finger hold)")
        self._weld(world, body)  # weld assist: only after the two-finger hold lifted it
        world.held = obj
        bp, bR = self._base_frame(world)
        world._physics_hold_R = bR.T @ R
        self._lift(world, gc["lift"], R, obj, joint)
        self._back_out(world, self._entry_point, R)
        self.go_carry(world, home)
        self._still_held(world, f"the {obj} {SLIPPED} out on the way up")

    def _tilt_lower(self, world: World, obj: str, point: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``point`` lowered by how much higher the far pad is than the grip where the IK tilts the hand
        (``grasp.tilt_half``, half the open fingers' span, times the finger axis' rise), keeping both pads
        ``floor_clearance`` over the object's bottom (the collision geometry's); as it is where the IK
        does not reach it or the hand points straight down.

        Far out (0.93 m off the base), the IK reaches the grip only with the hand 21 degrees off vertical:
        the far pad was 3.2 cm higher than the near one, came down on the top of a cereal box 3 cm deep
        beside it, and the grasp slipped twice and knocked the box over (Table 4 pickup_deliver-017)."""
        gc = self.pc(world)["grasp"]
        n = len(world.reach_trace)
        try:
            _, _, _, R = self._plan(world, point, DOWN, obj, fingers=u)
        except Failure:
            return point
        finally:
            del world.reach_trace[n:]  # a probe, not one of the action's reaches
        rise = float(gc["tilt_half"]) * abs(float(R[2, 0]))
        floor = float(self._corners(world, obj)[:, 2].min()) + float(gc["floor_clearance"]) + rise
        return np.array([point[0], point[1], min(float(point[2]), max(float(point[2]) - rise, floor))])

    def _grasp_once(self, world: World, obj: str, body: int) -> tuple[np.ndarray, bool | None]:
        """One try: over the object, down, close, probe lift. (grip R, whether joint paths were used),
        the second None when the fingers did not carry it."""
        gc = self.pc(world)["grasp"]
        point, u = self._grasp_target(world, obj)
        flat = gc.get("grip_height_of", {}).get(instance_symbol(obj))
        if flat is not None:
            # a spoon's handle, 1 cm thick, lies 0.5 to 1.5 cm over the surface; the fingertips reach 9 mm
            # past the grip point and the pads end 5 mm short of them: the grip aimed 1.2 cm up (its
            # middle, ``floor_clearance``) stopped there with a fingertip on the table and the pads closed
            # over the handle (Table 4 color_deliver-012, chill_deliver-009: slipped every try). Aimed at
            # the surface, the hand presses its fingertips on it and the pads close on the handle. (Only
            # this grasp's own moves: which grasp is taken, and the hand's clearance, are as before.)
            bottom = float(st.object_pos(world, obj)[2] + st.object_extent(world, obj).bottom)
            point = np.array([point[0], point[1], bottom + float(flat)])
        elif instance_symbol(obj) in gc.get("tilt_lower", []):
            point = self._tilt_lower(world, obj, point, u)
        R = self._align(world, u)
        pre = point + np.array([0.0, 0.0, gc["pre_height"]])
        ceiling = self._ceiling(world, point, body)
        if ceiling is not None:  # under a board (a shelf level, a cabinet's or the microwave's top): lower
            pre[2] = max(min(pre[2], ceiling - gc["overhead_clearance"]), point[2] + gc["min_pre_height"])
        roll, torso, q_arm, _ = self._plan(world, point, DOWN, obj)
        self._plan(world, pre, DOWN, f"above the {obj}")
        self._posture(world, q_arm)
        self._torso_goal, self._roll_goal = torso, roll
        z0 = float(st.object_pos(world, obj)[2])
        self._entry_point = self._front_entry(world, obj, pre)
        if self._entry_point is not None:  # in front of the overhang first, then in under it
            self._joint_reach(world, self._entry_point, DOWN, f"in front of the {obj}", fingers=R[:, 0])
        if gc.get("joint_pre", False):
            # over the object along a joint-space path to the IK posture (the OSC from the tucked carry
            # pose stalls short of far or low spots); under an overhang in short legs along the straight
            # line in: one joint path from the entry swung the hand up into the shelf's top board
            legs = [pre] if self._entry_point is None else self._legs(world, self._entry_point, pre)
            if self._entry_point is None:
                # from the carry pose to a hover above the pre-grasp pose first, then straight down: the
                # one joint path's curve dipped 5 cm below its end, over the object (the fingers
                # knocked a cereal box over on the table: bench_physics seed 62)
                hover = pre + np.array([0.0, 0.0, gc["hover"]])
                if ceiling is not None:
                    hover[2] = min(hover[2], ceiling - gc["overhead_clearance"])
                # ... where the arm posed there touches nothing (a tap's spout over a bottle in the sink:
                # the hand came down onto it from the hover, seed 5)
                if hover[2] > pre[2] + 0.01 and not self._posture_hits(world, hover, DOWN, f"over the {obj}", R[:, 0]):
                    try:
                        self._joint_reach(world, hover, DOWN, f"over the {obj}", fingers=R[:, 0])
                        legs = self._legs(world, hover, pre)
                    except Failure:  # out of the arm's reach up there: the one path
                        pass
            for leg in legs:
                self._joint_reach(world, leg, DOWN, f"above the {obj}", fingers=R[:, 0])
            _, R = self._grip_pose(world)
            R = self._align(world, R[:, 0])  # pointing straight down, fingers as the posture has them
        # rings keep the OSC's straight descent onto their wall (a joint path's curve meets the rim)
        joint = bool(gc.get("joint_descent", False)) and instance_symbol(obj) not in RINGS
        ok = self._take(world, {body}, point, R, obj, pre, joint=joint)
        if ok:  # probe lift: the fingers alone must carry it
            self._lift(world, gc["probe_lift"], R, obj, joint)
            rise = float(st.object_pos(world, obj)[2]) - z0
            a, b = self._pad_contacts(world, {body})
            ok = a and b and rise > 0.6 * gc["probe_lift"]
        return R, (joint if ok else None)

    def _side_target(
        self, world: World, obj: str, body: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, st.Region, float | None, float] | None:
        """(grip point, approach direction, finger direction, region, the hand's pitch down in degrees:
        None for ``grasp.side_pitch``, the height above the grip point the hand comes in at: 0 but for
        a rim) for a side grasp, or None.

        Taken for an object on or in a fixture of ``grasp.side_under`` whose grasp point has less than
        ``grasp.side_below`` to the board above: a hand pointing down then has link 6 about 0.3 m above
        the grip, in the board. The hand comes in level along the fixture's inward normal, fingers
        across horizontally, low on the object. A ring (its wall is pinched from above) so only in a
        box things go into level (``place.regrasp_in``), and only where ``_side_point`` takes it as it
        does for the regrasp on the top: a tape across, a mug by a handle that faces the hand (from
        above, the hand stopped 0.26 m short of a tape in the microwave it had been heated in: Table 4
        heat_deliver-011). A bowl or a mug with its handle away, too wide for the open fingers, is
        pinched by its rim where the wall runs along the approach (``_rim_point``): the hand comes in
        over the rim and goes down onto it (a hand over the front wall to pinch it had link 6 on the
        microwave's top at 30 degrees down, and was deflected 9 cm at 45).
        """
        gc = self.pc(world)["grasp"]
        loc = st.location_of(world, obj)
        if loc is None or loc[1] not in gc.get("side_under", []):
            return None
        ring = instance_symbol(obj) in RINGS
        boxed = loc[1] in self.pc(world)["place"].get("regrasp_in", [])
        if ring and not boxed:
            return None
        reg = st.fixture_region(world, loc[1])
        if reg is None:
            return None
        top_point, _ = self._grasp_target(world, obj)
        ceiling = self._ceiling(world, top_point, body)
        if ceiling is None or ceiling - top_point[2] >= gc["side_below"]:
            return None
        inward, u = self._inward(reg)
        point = self._side_point(world, obj, inward, u, max_width=gc["ring_max_width"] if ring else None)
        if point is None and boxed and instance_symbol(obj) in gc.get("rim_pinch", []):
            point = self._rim_point(world, obj, inward, u, reg)
            if point is not None:
                return point, inward, u, reg, self._rim_pitch(world, point, ceiling), float(gc["rim_hover"])
        turned = False
        if point is None and boxed and not ring:
            yawed = self._yawed_side(world, obj, inward, reg)
            if yawed is not None:
                (point, inward, u), turned = yawed, True
        if point is None:
            return None
        if not self._side_clear(world, reg, point, inward, u):
            return None  # the open hand (0.2 m across) would meet the side panel
        # in a box, a grip less than ``grasp.box_low`` over its floor: the forearm of a hand
        # ``grasp.side_pitch`` down hung onto the box's floor at its front edge and stopped the hand 3 cm
        # short of a bottle or a can in the time machine, the pads closing in front of it (Table 4
        # repair_deliver-015, -001, -023, -029); pointing ``grasp.box_pitch`` down, it clears. Less than
        # ``grasp.box_top`` under its top (a cup's or a footed cup's bowl, 0.12 m), the wrist of a hand
        # that far down met the top in the probe lift (link 6, 2 cm up): ``grasp.box_top_pitch``
        pitch = None
        if boxed:
            top = float(reg.centre[2] + reg.half[2])
            if point[2] - reg.bottom_z < float(gc["box_low"]):
                pitch = float(gc["box_pitch"])
            elif top - point[2] < float(gc["box_top"]):
                pitch = float(gc["box_top_pitch"])
        pts = self._corners(world, obj)
        bottom, height = float(pts[:, 2].min()), float(np.ptp(pts[:, 2]))
        if boxed and height < 2 * gc["side_low"]:
            # in a box, lower than the pads go over its floor with the hand pointing ``grasp.side_pitch``
            # down (a tape: they closed over its top edge; a lemon, 4 cm high: above its equator, and it
            # slipped): pointing ``grasp.low_pitch`` down (per box), the palm clears the floor with the
            # pads at half its height. In the time machine's taller cavity (0.26 m, the microwave's 0.22)
            # a lemon still slipped at 30 degrees, 4 of 4 Table 4 scenes (link 5 on the floor's front
            # edge): 40 took all 11 lemons and tapes there; in the microwave 40 put the wrist on its top.
            # A hand turned along a spoon lying across (``_yawed_side``) lost it at 35 and 40: ``turned``
            low = gc["low_pitch"]
            point = np.array([point[0], point[1], bottom + 0.5 * height])
            pitch = float(low["turned"] if turned else low.get(loc[1], gc["side_pitch"]))
        return point, inward, u, reg, pitch, 0.0

    def _yawed_side(
        self, world: World, obj: str, inward: np.ndarray, reg: st.Region
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """(grip point, approach, finger direction) of a side grasp that comes into a box turned up to
        ``grasp.side_yaw`` degrees off its inward normal, the least turn first, for a long thing
        lying across the opening (a banana, a spoon: along the fingers' line longer than they open,
        and from above the hand stopped 0.3 m short under the microwave's top); None: no turn fits
        it, or the turned hand would meet a side panel on its straight way in."""
        gc = self.pc(world)["grasp"]
        top, step = float(gc.get("side_yaw", 0.0)), float(gc.get("side_yaw_step", 5.0))
        for deg in sorted(np.arange(-top, top + 1e-6, step), key=lambda a: (abs(a), a)):
            if abs(deg) < 1e-6:
                continue
            a = math.radians(float(deg))
            turned = _rz(a) @ inward
            across = np.array([-turned[1], turned[0], 0.0])
            point = self._side_point(world, obj, turned, across)
            if point is not None and self._side_clear(world, reg, point, turned, across):
                return point, turned, across
        return None

    def _side_clear(self, world: World, reg: st.Region, point: np.ndarray, inward: np.ndarray, u: np.ndarray) -> bool:
        """Whether the open hand, ``grasp.side_room`` either side of the grip along ``u``, stays off the
        region's side panels on its straight way in along ``inward`` (inside the box only). Along the
        region's own inward normal that is the grip point's ``side_room`` to the panels."""
        gc = self.pc(world)["grasp"]
        room = float(gc["side_room"])
        if self._straight_in(reg, inward):
            return reg.half[1] - abs(float(reg.local(point)[1])) >= room
        depth = 2 * float(reg.half[0]) + float(gc["side_pre"])
        for t in np.arange(0.0, depth + 1e-9, 0.02):
            for side in (room, -room):
                q = reg.local(point - inward * t + u * side)
                if q[0] < reg.half[0] and abs(float(q[1])) > reg.half[1]:
                    return False
        return True

    def _rim_point(
        self, world: World, obj: str, inward: np.ndarray, u: np.ndarray, reg: st.Region
    ) -> np.ndarray | None:
        """Where a hand coming in along ``inward``, its fingers closing along ``u``, pinches a ring's
        wall: ``grasp.rim_depth`` below the rim, at the side (along ``u``) the arm comes in straighter
        to (nearer the arm's base across the opening: reaching across to the far side, the forearm
        met the box's side panel and the hand stopped 2 cm over the rim), of those that leave the hand
        ``grasp.side_room`` to the side panel and are away from a mug's handle. None: no such side."""
        gc = self.pc(world)["grasp"]
        p = st.object_pos(world, obj)
        e = st.object_extent(world, obj)
        wall = self._wall_radius(world, obj, e)
        z = p[2] + e.top - gc["rim_depth"]
        handle = self._mug_handle(world, obj)
        h = None if handle is None else world.d.geom_xpos[handle] - p
        arm = float(reg.local(world.d.xpos[world.m.body(ARM_BASE_BODY).id])[1])
        sides = []
        for s in (1.0, -1.0):
            q = np.array([*(p + s * u * wall)[:2], z])
            if not self._side_clear(world, reg, q, inward, u):
                continue  # the open hand (0.2 m across) would meet the side panel
            across = float(reg.local(q)[1])
            if h is not None and float(s * u @ h) > 0.5 * float(np.linalg.norm(h[:2])):
                continue  # the handle is on that side: the outer finger would close on it
            sides.append((abs(across - arm), s, q))
        return min(sides, key=lambda c: c[:2])[2] if sides else None

    def _rim_pitch(self, world: World, point: np.ndarray, ceiling: float) -> float:
        """Degrees down for a rim pinch at ``point`` under a board at ``ceiling``: the steepest with link
        6 (``grasp.hand_height`` up the hand's axis) ``grasp.rim_headroom`` under the board, within
        ``grasp.rim_pitch``. Steeper keeps the fingers' backs off the front wall and the forearm off the
        box's floor (a bowl in the time machine at 20 degrees: link 5 on its front edge; 25-34 room
        there), but a mug's rim in the microwave leaves room for 15 (at 20, link 6 met the top)."""
        gc = self.pc(world)["grasp"]
        lo, hi = (float(a) for a in gc["rim_pitch"])
        room = (ceiling - gc["rim_headroom"] - float(point[2])) / gc["hand_height"]
        return float(np.clip(math.degrees(math.asin(float(np.clip(room, -1.0, 1.0)))), lo, hi))

    @staticmethod
    def _inward(reg: st.Region) -> tuple[np.ndarray, np.ndarray]:
        """(level direction into the region's open face, the level direction across it)."""
        inward = -np.asarray(reg.rot[:, 0], dtype=float)
        inward[2] = 0.0
        inward /= max(float(np.linalg.norm(inward)), 1e-9)
        return inward, np.array([-inward[1], inward[0], 0.0])

    def _side_point(
        self,
        world: World,
        obj: str,
        inward: np.ndarray,
        u: np.ndarray,
        width: bool = True,
        max_width: float | None = None,
    ) -> np.ndarray | None:
        """Where a level hand coming in along ``inward``, its fingers closing along ``u``, takes ``obj``
        (standing upright): low on it, at its centre, or for a deep object (a banana lying along the
        approach) nearer the hand, so that at most ``grasp.side_depth`` of it is behind the grip (the
        palm is there); None when it is wider than the open fingers along ``u`` (with ``width``)."""
        gc = self.pc(world)["grasp"]
        handle = self._mug_handle(world, obj)
        if handle is not None:  # by the handle, pinched across its thickness; None unless it faces the hand
            h = world.d.geom_xpos[handle] - st.object_pos(world, obj)
            facing = float(-inward @ h) > 0.9 * float(np.linalg.norm(h[:2]))
            return world.d.geom_xpos[handle].copy() if facing or not width else None
        if instance_symbol(obj) == "cup" and world.cfg["objects"]["cup"].get("foot_h", 0.0):
            # across the foot, as from above, at its centre: the body is as wide as the fingers open (the
            # grip shifted towards the hand as for a deep body closed 5 cm in front of cup_2's foot)
            return self._grasp_target(world, obj)[0]
        pts = self._corners(world, obj)
        centre = (pts.max(0) + pts.min(0)) / 2
        depth = float(np.ptp(pts @ inward))
        centre = centre - inward * max(0.0, depth / 2 - gc["side_depth"])
        bottom, height = float(pts[:, 2].min()), float(np.ptp(pts[:, 2]))
        if width and float(np.ptp(pts @ u)) > (gc["max_width"] if max_width is None else max_width):
            return None
        else:
            z = bottom + max(gc["side_low"], min(0.5 * height, gc["side_high"]))
        return np.array([centre[0], centre[1], z])

    def _side_grasp(
        self,
        world: World,
        obj: str,
        body: int,
        point: np.ndarray,
        inward: np.ndarray,
        u: np.ndarray,
        entry: np.ndarray,
        attempts: int,
        home: np.ndarray,
        pitch: float | None = None,
        hover: float = 0.0,
        at_grip: bool = True,
    ) -> None:
        """In level from ``entry`` (in front of the fixture), close across the object, a probe lift on
        friction alone, then the weld assist, a small lift, and back out the way it came. ``pitch``:
        the hand points this many degrees down (None: ``grasp.side_pitch``). ``hover`` (a rim): the
        hand comes in this far above the grip point, over the rim, and goes straight down onto it.
        ``at_grip``: the probe lift asks the rise of the point the pads hold (else the thing's centre)."""
        gc = self.pc(world)["grasp"]
        speed = self.pc(world)["arm"]["joint_approach_speed"]
        self._entry_point = entry
        # pointing a little down: a level hand's forearm hangs below it and rested on the board's front
        # edge, which stopped the probe lift (link 5 on the shelf's middle board)
        inward = self._side_axis(world, inward, pitch)
        # low down (on a microwave's floor) the solve from the arm's own joints ends with the hand 40
        # degrees down, and the fingers missed the bread: then every posture is solved from the level
        # one, from a base rolled back to where the hand is level at the object (as ``_set_in_level``).
        # Always so in the boxes things are put into level (``place.regrasp_in``): from where the base
        # stood after opening the microwave, the plain solve was 8 degrees off, and the hand stopped 4 cm
        # short of the bread, the fingers closing on nothing
        kw: dict[str, Any] = {}
        pc = self.pc(world)["place"]
        tol = math.radians(float(pc["level_tolerance"]))
        loc = st.location_of(world, obj)
        boxed = loc is not None and loc[1] in pc.get("regrasp_in", [])
        if boxed or self._solve_axis(world, point, inward, roll_range(world), None)[1] > tol:
            roll = self._level_roll(world, [point], inward, also=[entry])
            if roll is not None:
                kw = {"seed": np.asarray(world.cfg["robot"]["arm_level_qpos"], dtype=float), "roll": False}
                self._roll_base(world, roll)
        for _ in range(attempts):
            self._grip = -1.0
            self._joint_reach(world, entry, inward, f"in front of the {obj}", fingers=u, **kw)
            pre = point + np.array([0.0, 0.0, hover]) if hover else point - inward * gc["side_pre"]
            for leg in self._legs(world, entry, pre):
                self._joint_reach(world, leg, inward, f"beside the {obj}", fingers=u, **kw)
            self._joint_reach(world, point, inward, obj, speed=speed, fingers=u, **kw)  # the base may roll in
            self._gripper(world, close=True)
            a, b = self._pad_contacts(world, {body})
            ok = a and b and self._finger_opening(world) > gc["min_opening"]
            if ok:
                g, _ = self._grip_pose(world)
                # the object where the pads hold it: a thing held off its centre tilts about its far
                # end, its centre rising half as much as the hand (a bowl pinched at its rim in the time
                # machine; a banana lying end-on in the box, taken 7 cm from its middle: its centre rose
                # 17 of the hand's 31 mm, the held point 30, and it counted as slipped: bench_pickup
                # --onto time_machine --only banana, 0/5). Fingers that slide up the thing leave that
                # point where it was, so its rise is whether the thing follows the hand
                z0 = float(st.object_pos(world, obj)[2])
                held_at = self._body_local(world, body, g)
                up = g + np.array([0.0, 0.0, gc["probe_lift"]])
                lift_kw = {"roll": False, **kw}
                self._joint_reach(world, up, inward, f"{obj} lifted", speed=speed, fingers=u, **lift_kw)
                # the object must follow the hand: the forearm, level under a low board, may rest on the
                # board's front edge and stop the hand short of the full probe lift (a can rose 18 of 30 mm)
                hand = float(self._grip_pose(world)[0][2] - g[2])
                if at_grip:
                    rise = float(self._body_world(world, body, held_at)[2] - g[2])
                else:
                    rise = float(st.object_pos(world, obj)[2]) - z0
                a, b = self._pad_contacts(world, {body})
                ok = a and b and hand > gc["side_min_lift"] and rise > 0.6 * hand
            if ok:
                break
            self._gripper(world, close=False)
            self._back_out(world, entry, self._grip_pose(world)[1])
        else:
            self.go_carry(world, home)
            raise Failure("ObjectNotPickedUp", f"the grasp of the {obj} {SLIPPED} (no two-finger hold)")
        self._weld(world, body)
        world.held = obj
        _, bR = self._base_frame(world)
        world._physics_hold_R = bR.T @ self._grip_pose(world)[1]
        self._back_out(world, entry, self._grip_pose(world)[1])
        self.go_carry(world, home)
        self._still_held(world, f"the {obj} {SLIPPED} out on the way back")

    @staticmethod
    def _body_local(world: World, body: int, point: np.ndarray) -> np.ndarray:
        """``point`` (world) in the frame of ``body`` as it is now."""
        return world.d.xmat[body].reshape(3, 3).T @ (np.asarray(point, dtype=float) - world.d.xpos[body])

    @staticmethod
    def _body_world(world: World, body: int, local: np.ndarray) -> np.ndarray:
        """The point ``local`` of ``body``'s frame, in the world now."""
        return world.d.xpos[body] + world.d.xmat[body].reshape(3, 3) @ local

    def _legs(self, world: World, a: np.ndarray, b: np.ndarray) -> list[np.ndarray]:
        """Points from ``a`` (excluded) to ``b`` (included) along the straight line, ``grasp.entry_leg`` apart."""
        n = max(1, math.ceil(float(np.linalg.norm(b - a)) / self.pc(world)["grasp"].get("entry_leg", 0.05)))
        return [a + (b - a) * (k / n) for k in range(1, n + 1)]

    def _surface_z(self, world: World, start: np.ndarray, up: bool, body: int) -> float | None:
        """The height of the first fixture surface on a vertical ray from ``start`` (up or down; None:
        none), skipping the object ``body``, the robot and visual-only geoms."""
        m, d = world.m, world.d
        robot = self._ctx(world)["robot_bodies"]
        step = np.array([0.0, 0.0, 1.0 if up else -1.0])
        start = np.array(start, dtype=float)
        geom = np.zeros(1, dtype=np.int32)
        exclude = body
        while True:
            dist = mujoco.mj_ray(m, d, start, step, None, 1, exclude, geom)
            if dist < 0:
                return None
            hit = int(m.geom_bodyid[geom[0]])
            if hit not in robot and m.geom_contype[geom[0]] + m.geom_conaffinity[geom[0]] > 0:
                return float(start[2] + step[2] * dist)
            start = start + step * (dist + 1e-4)  # a robot or visual-only geom: past it
            exclude = hit

    def _ceiling(self, world: World, point: np.ndarray, body: int) -> float | None:
        """The height of the first fixture surface straight above ``point`` (None: open above, as far as
        the hand would go), from a ray that skips the object itself and the robot."""
        gc = self.pc(world)["grasp"]
        z = self._surface_z(world, point, True, body)
        return None if z is None or z - point[2] > gc["pre_height"] + gc["overhead_clearance"] else z

    def _lift(self, world: World, dz: float, R: np.ndarray, obj: str, joint: bool) -> None:
        """Raise the grip ``dz`` straight up: along a joint-space path with ``joint`` (as the descent
        came), else with the OSC."""
        gc = self.pc(world)["grasp"]
        g, _ = self._grip_pose(world)
        up = g + np.array([0.0, 0.0, dz])
        if joint:
            speed = self.pc(world)["arm"]["joint_approach_speed"]
            try:
                self._joint_reach(world, up, DOWN, f"{obj} lifted", roll=False, speed=speed, fingers=R[:, 0])
                return
            except Failure:
                pass  # no IK posture up there from here: the OSC lifts it
        self.move_grip(world, up, R, speed=gc["approach_speed"])

    # -- placing -----------------------------------------------------------------------------
    def _offset(self, world: World, obj: str) -> np.ndarray:
        """The held object's position minus the grip site's (world)."""
        return st.object_pos(world, obj) - self._grip_pose(world)[0]

    def _hold_R(self, world: World) -> np.ndarray:
        _, bR = self._base_frame(world)
        return bR @ world._physics_hold_R

    def _level_hold(self, world: World) -> bool:
        """The held object was taken from the side: it is carried and put down with the hand level, upright."""
        return world.held is not None and self.grasp_kind == "side"

    def _hold_axis(self, world: World) -> np.ndarray:
        """The hand's approach axis for putting the held object down: down, or level as it was taken."""
        return self._hold_R(world)[:, 2] if self._level_hold(world) else DOWN

    def _entry(self, world: World, pos: np.ndarray) -> np.ndarray | None:
        """For a spot inside a container opening at the front: the grip point in front of its opening at
        the spot's height (None for one of ``place.from_above``: a drawer's tray is gone into over its
        rim; through its front wall, the held lemon pushed the tray shut, insert_in_device-023)."""
        found = self._region_at(world, pos, st.CONTAINERS)
        if found is None or found[0] in self.pc(world)["place"].get("from_above", []):
            return None
        return self._in_front(world, found[1], pos)

    def _over_rim(self, world: World, obj: str, pos: np.ndarray, off: np.ndarray) -> float:
        """For a spot in a container of ``place.from_above``: the least grip height at which ``obj``
        (held ``off`` from the grip, resting centre ``pos``) clears the container's rim by
        ``place.rim_clearance``; elsewhere -inf."""
        pc = self.pc(world)["place"]
        found = self._region_at(world, pos, pc.get("from_above", []))
        if found is None:
            return -math.inf
        reg = found[1]
        rim = max(float(reg.to_world(np.array([sx, sy, 1.0]) * reg.half)[2]) for sx in (-1, 1) for sy in (-1, 1))
        return rim + float(pc["rim_clearance"]) - float(off[2]) - st.object_extent(world, obj).bottom

    @staticmethod
    def _region_at(world: World, pos: np.ndarray, names) -> tuple[str, st.Region] | None:
        """(fixture, its placement region) for the first of ``names`` in the scene whose region holds
        ``pos`` (2 cm margin); None: none."""
        for name in names:
            reg = st.fixture_region(world, name)
            if reg is not None and reg.contains(pos, margin=0.02):
                return name, reg
        return None

    def _drop(self, world: World, obj: str, pos: np.ndarray) -> tuple[str, np.ndarray] | None:
        """For a spot in an open bin (``place.drop_into``): the bin and where the held object's
        centre is let go, ``place.drop_height`` above its rim; None for any other spot."""
        pc = self.pc(world)["place"]
        found = self._region_at(world, pos, pc.get("drop_into", []))
        if found is None:
            return None
        name, reg = found
        rim = float(reg.centre[2] + reg.half[2])
        return name, np.array([pos[0], pos[1], rim + pc["drop_height"] - st.object_extent(world, obj).bottom])

    def can_release(self, world: World, obj: str, pos: np.ndarray) -> bool:
        m, d = world.m, world.d
        if not self._open_above(world, obj, pos):
            return False
        off = self._offset(world, obj)
        axis = self._hold_axis(world)
        lift = self.pc(world)["place"]["lift"]
        drop = self._drop(world, obj, pos)
        if drop is not None:
            pos, lift = drop[1], 0.0
        regrasp = self._regrasp_into(world, pos)
        if regrasp is not None:  # it goes in level, taken from the side (the regrasp on the top is not planned)
            inward, u = self._inward(regrasp[1])
            if self._narrow_turn(world, obj, u) is None:
                return False
            point = self._side_point(world, obj, inward, u, width=False)  # as it stands now, not turned
            off, axis = st.object_pos(world, obj) - point, self._side_axis(world, inward)
        if regrasp is not None:
            # in level, as _set_in_level goes: from one base pose, the hand level (the entry in front
            # is checked there)
            return self._level_roll(world, [pos - off + np.array([0.0, 0.0, lift])], axis) is not None
        if self._level_hold(world):  # held from the side: planned as _set_in_level goes, on a surface too
            way = self._level_way(world, obj, pos, self._entry(world, pos))
            return self._level_roll(world, [way["above"]], way["axis"], also=[way["e"]]) is not None
        q0 = d.qpos.copy()
        r = world.arm.solve(pos - off + np.array([0.0, 0.0, lift]), axis, roll=roll_range(world))
        d.qpos[:] = q0
        mujoco.mj_kinematics(m, d)
        return r.ok(world.arm.tolerance)

    def _open_above(self, world: World, obj: str, pos: np.ndarray) -> bool:
        """Whether a spot ``pos`` (``obj``'s centre resting there) in a fixture of ``place.open_above``
        has nothing over the object's footprint up to ``place.open_above_clearance`` over its top:
        the back of an open drawer's tray is under the drawer's top board (0.7 m ahead of the base,
        a bottle set down there stood on the board, 0.16 m above the spot: insert_in_device-000), and a
        hand pointing down, its grip where it lets the thing go, is clear there (``_hand_clear``)."""
        pc = self.pc(world)["place"]
        if self._region_at(world, pos, pc.get("open_above", [])) is None:
            return True
        e = st.object_extent(world, obj)
        body = world.env.movable_body_ids[obj]
        top = float(pos[2] + e.top)
        for dx, dy in ((0, 0), (1, 0), (-1, 0), (0, 1), (0, -1)):
            start = np.array([pos[0] + dx * e.radius, pos[1] + dy * e.radius, top + 0.005])
            z = self._surface_z(world, start, True, body)
            if z is not None and z < top + float(pc["open_above_clearance"]):
                return False
        return self._level_hold(world) or self._hand_turn(world, obj, pos) is not None

    def _hand_turn(self, world: World, obj: str, pos: np.ndarray) -> float | None:
        """For a hand pointing down letting ``obj`` go at ``pos``: of no turn and a quarter turn either
        way about the vertical (as ``_set_down``'s ``turn``), the first whose hand is clear of what is
        around (``_hand_clear``, and no fixture box over the hand's whole volume, points 1 cm apart:
        the tray's 2 cm walls fall between its rays); None: none is. A lemon let go 0.1 m from the
        drawer tray's side wall: the palm came down on the wall 8 cm above the spot."""
        gc = self.pc(world)["grasp"]
        body = world.env.movable_body_ids[obj]
        u0 = self._hold_R(world)[:, 0].copy()
        u0[2] = 0.0
        u0 /= max(float(np.linalg.norm(u0)), 1e-9)
        along, across = np.linspace(-1.0, 1.0, 21) * gc["hand_half"], np.linspace(-1.0, 1.0, 9) * 0.04
        heights = np.linspace(gc["hand_clearance"], gc["hand_height"], 8)
        grid = np.array([(a, b, h) for a in along for b in across for h in heights])
        for turn in (0.0, math.pi / 2, -math.pi / 2):
            u = _rz(turn) @ u0
            v = np.cross(np.array([0.0, 0.0, 1.0]), u)
            grip = pos - _rz(turn) @ self._offset(world, obj)
            if not self._hand_clear(world, grip, u, body):
                continue
            pts = grip + grid[:, :1] * u + grid[:, 1:2] * v + grid[:, 2:] * np.array([0.0, 0.0, 1.0])
            if not self._in_fixture_box(world, pts):
                return turn
        return None

    def spot_preference(self, world: World, target: str | None = None) -> np.ndarray | None:
        """In a box of ``place.regrasp_in``, the middle of its floor: only there does the 0.2 m hand
        have ``grasp.side_room`` to either side panel to take it out again (put in 0.7 m ahead of a
        base standing off to one side, a bottle was against the time machine's side panel, and the
        hand came for it from above and stopped 0.14 m short: repair_deliver-021). Elsewhere a
        thing goes down nearest ``place.prefer_ahead`` straight in front of the base: a can set
        down in a counter's far corner (0.79 m out) slipped on the re-pickup three times in a row. So
        does one held from the side since it goes down along joint paths (``_set_in_level``; the OSC
        did not get the level hand down 0.68 m ahead): at random, the bread heated in
        scripts/demo_physics.py was to go 0.98 m out on the table, the level reach 3 cm short."""
        if target in self.pc(world)["place"].get("regrasp_in", []):
            reg = st.fixture_region(world, target)
            if reg is not None:
                return reg.to_world(np.zeros(3))[:2]
        x, y, yaw = world.base_pose()
        ahead = float(self.pc(world)["place"]["prefer_ahead"])
        return np.array([x + ahead * math.cos(yaw), y + ahead * math.sin(yaw)])

    def release(self, world: World, obj: str, pos: np.ndarray) -> None:
        drop = self._drop(world, obj, pos)
        if drop is not None:
            self._drop_into(world, obj, *drop)
            return
        regrasp = self._regrasp_into(world, pos)
        if regrasp is not None:
            self._regrasp_level(world, obj, pos, *regrasp)
        turn = 0.0
        if regrasp is None and not self._level_hold(world):
            if self._region_at(world, pos, self.pc(world)["place"].get("open_above", [])) is not None:
                turn = self._hand_turn(world, obj, pos) or 0.0
        self._set_down(world, obj, pos, self._entry(world, pos), turn=turn)
        missed = self.missed_spot(world, obj, pos)
        if missed is not None:
            raise Failure("TargetInaccessible", missed)

    def missed_spot(self, world: World, obj: str, pos: np.ndarray) -> str | None:
        """Why ``obj``, let go, is not placed at the spot ``pos`` (None: it is): it rests on nothing, or
        higher or lower than ``place.rest_tolerance`` from it, or further off in plan and not on or in
        what the spot is on or in (a banana turned as it was let go in the microwave, 0.12 m off its
        spot, a mug 0.16 m: reported as failed, the heat missions did not go on to close and run it;
        17 such places in the Table 4 run at 3359bb3)."""
        tol = float(self.pc(world)["place"]["rest_tolerance"])
        rest = st.object_pos(world, obj)
        off_xy = float(np.linalg.norm((rest - pos)[:2]))
        where = st.location_of(world, obj)
        aside = off_xy > tol and where != st.location_at(world, pos, obj)
        if where is None or aside or abs(rest[2] - pos[2]) > tol:
            at = f"{where[0]} the {where[1]}" if where else "on nothing it can rest on"
            return f"the {obj} came to rest {off_xy:.2f} m beside and {rest[2] - pos[2]:+.2f} m above the spot ({at})"
        return None

    def _set_down(
        self,
        world: World,
        obj: str,
        pos: np.ndarray,
        entry: np.ndarray | None,
        turn: float = 0.0,
        out: np.ndarray | None = None,
    ) -> None:
        """Lower the held object onto ``pos`` (in through the opening from ``entry``, for a spot inside
        a container), let go, retract to the carry pose and let it settle. ``turn``: the hand turns
        the object this much about the vertical on the way (radians); ``out``: after the retract up,
        the hand moves by this much (level) before it goes down to the carry pose."""
        if self._level_hold(world):
            # on an open surface too (the spot itself as the way in): the OSC stalled the level hand 4 cm
            # over the table and let a milk carton go there; it fell over (seeds 25, 66)
            self._set_in_level(world, obj, pos, entry)
            return
        pc = self.pc(world)["place"]
        home = np.array(world.base_pose()[:2])
        off = _rz(turn) @ self._offset(world, obj)
        R = _rz(turn) @ self._hold_R(world)
        goal = pos - off
        above = goal + np.array([0.0, 0.0, pc["lift"]])
        rim = self._over_rim(world, obj, pos, off)  # -inf but over a from_above container's rim
        roll, torso, q_arm, _ = self._plan(world, above, self._hold_axis(world), f"the spot for {obj}")
        self._posture(world, q_arm)
        body = world.env.movable_body_ids[obj]
        if entry is not None:  # through the opening: in at the spot's height, then over the spot
            e = entry - off + np.array([0.0, 0.0, pc["lift"]])
            self.move_grip(world, e + np.array([0.0, 0.0, pc["clearance"]]), R, torso=torso, roll=roll)
            self.move_grip(world, e, R, torso=torso)
            self.move_grip(world, above, R, torso=torso, speed=pc["speed"])
        else:
            over = above + np.array([0.0, 0.0, pc["clearance"]])
            over[2] = max(over[2], rim)
            self.move_grip(world, over, R, torso=torso, roll=roll)
            self.move_grip(world, above, R, torso=torso, speed=pc["speed"])
        self._still_held(world, f"the {obj} was lost on the way to the spot")
        self.move_grip(
            world, goal, R, torso=torso, speed=pc["speed"], stop=lambda: self._touches(world, {body}), tol=0.005
        )
        high = float(self._grip_pose(world)[0][2] - goal[2])
        if high > pc["lift"] + pc["let_go_above"] and not self._touches(world, {body}):
            # the arm stopped short above the spot: letting go there dropped a cup 20 cm and it fell over
            self.go_carry(world, home)
            raise Failure(
                "TargetOutOfRange", f"the arm could not lower the {obj} onto the spot ({high:.2f} m above it)"
            )
        level = self._level_hold(world)
        self._open_hand(world)
        g, _ = self._grip_pose(world)
        if entry is not None:
            self.move_grip(world, g + np.array([0.0, 0.0, 0.02]), R, torso=torso)
            self.move_grip(world, entry - off + np.array([0.0, 0.0, pc["lift"] + 0.02]), R, torso=torso)
        else:
            if level:  # taken from the side: out along the approach first; straight up, the open
                # fingers caught a cup's wider lip and tipped it over
                axis = R[:, 2].copy()
                axis[2] = 0.0
                g = g - axis / max(float(np.linalg.norm(axis)), 1e-9) * pc["side_back"]
                self.move_grip(world, g, R, torso=torso)
            up = max(float(pc["retract"]), rim - float(g[2]))
            self.move_grip(world, g + np.array([0.0, 0.0, up]), R, torso=torso)
        if out is not None:
            self.move_grip(world, self._grip_pose(world)[0] + out, R, torso=torso)
        self.go_carry(world, home)
        self.hold(world, pc["rest_steps"])

    def _set_in_level(self, world: World, obj: str, pos: np.ndarray, entry: np.ndarray | None) -> None:
        """A level-held object into a container: along joint-space paths (as the side grasp came) to
        in front of the opening at the spot's height, in over the spot in short legs, down until it
        touches, let go, and back out the same way. The OSC does not hold a level hand that low: it
        stopped at the opening's top and let the bread go in front of the microwave.

        The hand is turned so that the object stands upright (the level carry tilts it back by the
        side grasp's pitch), and every posture is solved from ``robot.arm_level_qpos``: from the arm's
        own joints the solve ended with the hand 40 to 60 degrees down at the cavity's height.

        ``entry`` None (an open surface): in over the spot itself, and out back along the approach
        by ``place.side_back`` (straight up, the open fingers caught a cup's lip).
        """
        pc = self.pc(world)["place"]
        speed = self.pc(world)["arm"]["joint_approach_speed"]
        level = np.asarray(world.cfg["robot"]["arm_level_qpos"], dtype=float)
        home = np.array(world.base_pose()[:2])
        body = world.env.movable_body_ids[obj]
        g, _ = self._grip_pose(world)
        way = self._level_way(world, obj, pos, entry)
        axis, u, goal, above, e, leave = (way[k] for k in ("axis", "u", "goal", "above", "e", "leave"))
        for attempt in range(2):
            roll = self._level_roll(world, [above], axis, also=[e])
            if roll is None:
                raise Failure(
                    "TargetOutOfRange", f"the arm cannot hold the {obj} level at the spot from where it stands"
                )
            self._roll_base(world, roll)  # stand where the hand is level all the way in, and stay there
            try:
                self._plan(world, above, axis, f"the spot for {obj}", roll=False, fingers=u, seed=level)
                break
            except Failure:
                # the base stops within its tolerance of the roll (the demo's bread, 0.98 m out on the
                # table: it rolled 47 of 60 mm and the reach was 3 cm short): once more from where it
                # stands (there the second roll was 1 cm, too small to drive; the spot ahead is what
                # took it down)
                if attempt or abs(roll) <= 0.01:
                    raise

        def reach(point: np.ndarray, label: str, **kw: Any) -> None:  # the base stays (as can_release plans)
            self._joint_reach(world, point, axis, label, roll=False, fingers=u, seed=level, **kw)

        # back out level over the entry first, then down to it: the carry pose may hold it over the
        # container's top, and a swing straight down to the entry caught it on the top's front edge
        for leg in (np.array([e[0], e[1], max(g[2], e[2])]), e):
            reach(leg, f"in front of the spot for {obj}")
        for leg in self._legs(world, e, above):
            reach(leg, f"the spot for {obj}")
        self._still_held(world, f"the {obj} was lost on the way to the spot")

        def touch() -> bool:
            return self._touches(world, {body})

        # the posture for the spot may leave it a little above the floor (the joints sag under the
        # load): on down until it touches, by at most twice ``place.lift`` more
        for z in (0.0, 2 * pc["lift"]):
            if touch():
                break
            reach(goal - np.array([0.0, 0.0, z]), f"the spot for {obj}", speed=speed, stop=touch)
        self._open_hand(world)
        g, _ = self._grip_pose(world)
        back = g + np.array([0.0, 0.0, 0.02])
        for leg in [back, *self._legs(world, back, leave + np.array([0.0, 0.0, 0.02]))]:
            reach(leg, f"out of the spot for {obj}")
        self.go_carry(world, home)
        self.hold(world, pc["rest_steps"])

    def _level_way(self, world: World, obj: str, pos: np.ndarray, entry: np.ndarray | None) -> dict[str, np.ndarray]:
        """The way of a level-held ``obj`` onto ``pos`` (``_set_in_level``; ``can_release`` plans the
        same): the hand's ``axis`` and finger direction ``u`` that stand the object upright (the level
        carry tilts it back by the side grasp's pitch), the grip's ``goal`` and ``above`` it, its way in
        ``e`` (in front of the opening; ``above`` on an open surface) and ``leave`` out."""
        pc = self.pc(world)["place"]
        body = world.env.movable_body_ids[obj]
        g, Rg = self._grip_pose(world)
        Rc = _upright(world.d.xmat[body].reshape(3, 3)[:, 2])
        axis, u = Rc @ Rg[:, 2], Rc @ Rg[:, 0]
        off = Rc @ self._offset(world, obj)
        goal = pos - off
        above = goal + np.array([0.0, 0.0, pc["lift"]])
        flat = np.array([axis[0], axis[1], 0.0]) / max(float(np.linalg.norm(axis[:2])), 1e-9)
        if entry is None:
            e, leave = above, above - flat * pc["side_back"]
        else:
            # the entry is for the grip: held from the side the object reaches ahead of it (a mug by its
            # handle, 9 cm: its far side met the microwave's front on the way down)
            ahead = max(0.0, float(np.max((self._corners(world, obj) - g) @ flat)))
            out = pc["entry_out"] - pc["level_entry_out"]  # nearer the opening: the hand is level only near it
            e = entry - off - flat * (ahead - out) + np.array([0.0, 0.0, pc["lift"]])
            leave = e
        return {"axis": axis, "u": u, "goal": goal, "above": above, "e": e, "leave": leave}

    def _level_roll(
        self, world: World, points: list[np.ndarray], axis: np.ndarray, also: list[np.ndarray] = ()
    ) -> float | None:
        """A roll of the base (m along its heading, within ``roll_range``) from which the IK, solved
        from ``robot.arm_level_qpos``, reaches every point with the hand within
        ``place.level_tolerance`` degrees of ``axis``, and the points ``also`` at all; the one nearest
        standing still. None: none.

        Where the base stops in front of a microwave the arm reaches the cavity's floor only with the
        hand 30 to 40 degrees down; rolled back 0.3 m, within 5 (the object then stands upright).
        """
        tol = math.radians(float(self.pc(world)["place"]["level_tolerance"]))
        level = np.asarray(world.cfg["robot"]["arm_level_qpos"], dtype=float)
        lo, hi = roll_range(world)
        candidates = [0.0] + [self._solve_axis(world, p, axis, (lo, hi), level)[2] for p in points] + [lo]
        for roll in sorted(set(round(c, 3) for c in candidates), key=abs):
            fixed = (roll, roll)
            if all(
                ok and err <= tol for ok, err, _ in (self._solve_axis(world, p, axis, fixed, level) for p in points)
            ):
                if all(self._solve_axis(world, p, axis, fixed, level)[0] for p in also):
                    return roll
        return None

    def _roll_base(self, world: World, roll: float) -> None:
        """Drive the base ``roll`` metres along its heading (as far as physics lets it; not for < 1 cm)."""
        if abs(roll) > 0.01:
            x, y, yaw = world.base_pose()
            self._go(world, (x + roll * math.cos(yaw), y + roll * math.sin(yaw), yaw))

    def _solve_axis(
        self, world: World, point: np.ndarray, axis: np.ndarray, roll: tuple[float, float], seed: np.ndarray | None
    ) -> tuple[bool, float, float]:
        """A kinematic IK check from the robot's pose now (the arm's joints ``seed`` if given): (reached,
        the hand's angle off ``axis`` there in radians, the base roll it used); the pose is put back."""
        m, d = world.m, world.d
        q0 = d.qpos.copy()
        try:
            if seed is not None:
                d.qpos[world._arm_qadr] = seed
                mujoco.mj_kinematics(m, d)
            r = world.arm.solve(point, axis, roll=roll)
            z = d.site_xmat[self._ctx(world)["site"]].reshape(3, 3)[:, 2]
            return r.ok(world.arm.tolerance), math.acos(float(np.clip(z @ axis, -1.0, 1.0))), float(r.q[0])
        finally:
            d.qpos[:] = q0
            mujoco.mj_kinematics(m, d)

    # -- the regrasp for a low container -------------------------------------------------------
    def _regrasp_into(self, world: World, pos: np.ndarray) -> tuple[str, st.Region] | None:
        """(container, its region) when ``pos`` is inside one of ``place.regrasp_in`` and the object is
        held from above: a hand pointing down takes ``grasp.hand_height`` above the grip (link 6), more
        than the cavity has, so it must go in level, taken from the side. None otherwise."""
        if self._level_hold(world):
            return None
        return self._region_at(world, pos, self.pc(world)["place"].get("regrasp_in", []))

    def _side_axis(self, world: World, inward: np.ndarray, pitch_deg: float | None = None) -> np.ndarray:
        """The side grasp's approach axis: ``inward``, pointing ``grasp.side_pitch`` degrees down (or
        ``pitch_deg``)."""
        if pitch_deg is None:
            pitch_deg = self.pc(world)["grasp"].get("side_pitch", 0.0)
        pitch = math.radians(float(pitch_deg))
        return math.cos(pitch) * inward + np.array([0.0, 0.0, -math.sin(pitch)])

    def _narrow_turn(self, world: World, obj: str, u: np.ndarray) -> float | None:
        """The turn about the vertical (radians, within a quarter turn) after which the held object is
        narrowest along ``u``, for the open fingers (a banana or a cereal box lying across); None
        when it is still too wide (a bowl, a plate). A mug is turned with its handle to the hand."""
        gc = self.pc(world)["grasp"]
        if instance_symbol(obj) == "cup" and world.cfg["objects"]["cup"].get("foot_h", 0.0):
            return 0.0  # taken across its foot (``_side_point``)
        handle = self._mug_handle(world, obj)
        if handle is not None:  # a mug (0.08 across) is taken by its handle: turned to face the hand
            h = world.d.geom_xpos[handle] - st.object_pos(world, obj)
            back = np.array([-u[1], u[0], 0.0])  # -inward: towards the robot
            return _wrap(math.atan2(back[1], back[0]) - math.atan2(h[1], h[0]))
        pts = self._corners(world, obj)
        # the narrowest way across (a lemon 6.8 cm long slipped from fingers that open 8), a
        # centimetre of width worth a radian of turn
        width, a = min((float(np.ptp(pts @ (_rz(-a) @ u))) + 0.01 * abs(a), a) for a in np.linspace(-1.5, 1.5, 13))
        return float(a) if width - 0.01 * abs(a) <= gc["max_width"] else None

    @staticmethod
    def _mug_handle(world: World, obj: str) -> int | None:
        """A mug's handle geom (None for anything else)."""
        if instance_symbol(obj) != "mug":
            return None
        names = {g: mujoco.mj_id2name(world.m, mujoco.mjtObj.mjOBJ_GEOM, g) or "" for g in world.contact_geoms[obj]}
        return next((g for g, n in names.items() if n.endswith("handle")), None)

    def _top_spot(self, world: World, obj: str, reg: st.Region, pos: np.ndarray, name: str) -> np.ndarray:
        """Where the held object stands on the container's top for the regrasp: in line with ``pos``,
        its front ``place.regrasp_front`` behind the opening's front edge (the level hand reaches it
        from in front without its forearm over the top)."""
        pc = self.pc(world)["place"]
        e = st.object_extent(world, obj)
        local = reg.local(pos)
        probe = reg.to_world(np.array([reg.half[0] - e.radius - pc["regrasp_front"], local[1], reg.half[2]]))
        start = probe + np.array([0.0, 0.0, pc["regrasp_probe"]])
        top = self._surface_z(world, start, False, world.env.movable_body_ids[obj])
        if top is None or not 0.0 <= top - probe[2] <= 0.1:
            raise Failure("TargetInaccessible", f"no room on the {name}'s top to take the {obj} from the side")
        return np.array([probe[0], probe[1], top - e.bottom + 0.003])

    def _regrasp_level(self, world: World, obj: str, pos: np.ndarray, name: str, reg: st.Region) -> None:
        """Set the held object down on the container's top, take it again from the side (level, as
        under a shelf's board) and carry it level: it then goes in through the opening level.

        The top-down hand does not fit into a microwave or time machine (0.24 and 0.28 m inside;
        link 6 is 0.3 m above the grip), and nothing taken from an open surface came in level.
        """
        gc = self.pc(world)["grasp"]
        inward, u = self._inward(reg)
        turn = self._narrow_turn(world, obj, u)
        if turn is None:
            raise Failure(
                "TargetInaccessible",
                f"the {obj} is too wide to take from the side, and a hand from above does not fit into the {name}",
            )
        spot = self._top_spot(world, obj, reg, pos, name)
        # then back over the edge before the carry pose: its way down swept the fingers through a
        # mug's handle (facing the robot now) and off the top
        out = -inward * (st.object_extent(world, obj).radius + self.pc(world)["place"]["entry_out"])
        self._set_down(world, obj, spot, None, turn=turn, out=out)
        rest = st.object_pos(world, obj)
        if float(np.linalg.norm(rest - spot)) > self.pc(world)["place"]["rest_tolerance"]:
            raise Failure("TargetInaccessible", f"the {obj} did not stay on the {name}'s top for the regrasp")
        point = self._side_point(world, obj, inward, u)
        if point is None:  # it came to rest turned: now wider across than the open fingers
            raise Failure("ObjectNotPickedUp", f"the {obj} on the {name}'s top is too wide to take from the side")
        home = np.array(world.base_pose()[:2])
        body = world.env.movable_body_ids[obj]
        attempts = max(1, int(gc.get("attempts", 1)))
        self.grasp_kind = "side"  # carried level from here (the carry pose would lay it on its side)
        # the centre must rise with the hand here: a banana held by its near end, tilted 40 degrees, passed
        # the held point's check, and on the way into the time machine it fell to the floor in front of it
        # (Table 4 repair_deliver-002, -003 at 27002c7); taken as before, it stays on the top ("slipped")
        entry = self._in_front(world, reg, point)
        self._side_grasp(world, obj, body, point, inward, u, entry, attempts, home, at_grip=False)

    def _drop_into(self, world: World, obj: str, bin_name: str, at: np.ndarray) -> None:
        """Over the open bin, let go at ``at`` (the held object's centre) and retract; the object must
        then rest in the bin (``st.location_of``), else ``TargetInaccessible``."""
        pc = self.pc(world)["place"]
        home = np.array(world.base_pose()[:2])
        off = self._offset(world, obj)
        R = self._hold_R(world)
        goal = at - off
        roll, torso, q_arm, _ = self._plan(world, goal, DOWN, f"the spot over the {bin_name} for {obj}")
        self._posture(world, q_arm)
        above = goal + np.array([0.0, 0.0, pc["clearance"]])
        self.move_grip(world, above, R, torso=torso, roll=roll)

        def short() -> float:  # how far the hand is (level) from where it lets go
            return float(np.linalg.norm((self._grip_pose(world)[0] - goal)[:2]))

        if short() > pc["drop_tolerance"]:
            # the straight way over the bin met a fixture (link 5 on a shelf beside the trash can: the
            # hand opened 0.48 m short and the bowl fell onto the shelf, pickup_deliver-000): a joint path
            try:
                torso, _ = self._joint_reach(world, above, R[:, 2], f"over the {bin_name}", fingers=R[:, 0])
            except Failure:
                pass
        if short() <= pc["drop_tolerance"]:
            self.move_grip(world, goal, R, torso=torso, speed=pc["speed"])
        self._still_held(world, f"the {obj} was lost on the way to the {bin_name}")
        if short() > pc["drop_tolerance"]:  # not over the bin: it stays in the hand
            miss = short()
            self.go_carry(world, home)
            self._still_held(world, f"the {obj} was lost on the way back from the {bin_name}")
            raise Failure(
                "TargetOutOfRange", f"the arm could not get the {obj} over the {bin_name} ({miss:.2f} m short)"
            )
        self._open_hand(world)
        g, _ = self._grip_pose(world)
        self.move_grip(world, g + np.array([0.0, 0.0, pc["retract"]]), R, torso=torso)
        self.go_carry(world, home)
        self.hold(world, pc["rest_steps"])
        loc = st.location_of(world, obj)
        if loc is None or loc[1] != bin_name:
            raise Failure("TargetInaccessible", f"the {obj} fell beside the {bin_name}, not into it")

    # -- articulations -----------------------------------------------------------------------
    def _site_path(
        self, world: World, joint: str, values: np.ndarray, site: str
    ) -> list[tuple[np.ndarray, np.ndarray]]:
        """The site's position and its body's rotation at each joint value (model axis and origin)."""
        m, d = world.m, world.d
        sid = m.site(site).id
        return _at_joint_values(
            world,
            joint,
            values,
            lambda: (d.site_xpos[sid].copy(), d.xmat[m.site_bodyid[sid]].reshape(3, 3).copy()),
        )

    def handle_target(
        self, world: World, joint: str, site: str
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(grip point, pre-grasp point, grip R, face normal) for the handle at ``site`` where the part
        is now: driving round an open door, and the first reach, nudge it (aimed at the angle read
        before the drive, the fingers closed 2 cm in front of the cabinet's bar)."""
        ac = self.pc(world)["articulation"]
        adr = world.m.jnt_qposadr[world.m.joint(joint).id]
        p0, Rb0 = self._site_path(world, joint, np.array([float(world.d.qpos[adr])]), site)[0]
        R0, normal = self._handle_grip(world, joint, Rb0)
        point = p0 - normal * ac["depth"]
        return point, point + normal * ac["pre_distance"], R0, normal

    def _handle_grip(self, world: World, joint: str, Rb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Grip orientation for a handle: pointing into the closed face, fingers across the bar."""
        m = world.m
        fixture = next(n for n, fx in world.env.fixtures.items() if joint.startswith(fx.naming_prefix))
        Rf = world.d.xmat[world.env.fixture_body_ids[fixture]].reshape(3, 3)
        jid = m.joint(joint).id
        normal = Rf[:, 0].copy()
        if abs(float(world.d.xaxis[jid][2])) > 0.9:  # a door: its face turns with it
            normal = Rb[:, 0].copy()
            normal[2] = 0.0
            normal /= max(np.linalg.norm(normal), 1e-9)
        x = Rb[:, 1].copy()  # door bar (vertical), drawer knob and lever (along the normal): across, horizontally
        x[2] = 0.0
        x /= max(np.linalg.norm(x), 1e-9)
        z = -normal
        return np.column_stack([x, np.cross(z, x), z]), normal

    def _part_motion(self, world: World, joint: str, values: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """The rigid motion (R, t: p -> R p + t) of the joint's body from its pose now to each value."""
        m, d = world.m, world.d
        body = m.jnt_bodyid[m.joint(joint).id]
        x0, R0 = d.xpos[body].copy(), d.xmat[body].reshape(3, 3).copy()

        def motion() -> tuple[np.ndarray, np.ndarray]:
            R = d.xmat[body].reshape(3, 3) @ R0.T
            return R, d.xpos[body] - R @ x0

        return _at_joint_values(world, joint, values, motion)

    @staticmethod
    def _carry_base(R: np.ndarray, t: np.ndarray, pose: tuple[float, float, float]) -> tuple[float, float, float]:
        p = R @ np.array([pose[0], pose[1], 0.0]) + t
        return float(p[0]), float(p[1]), _wrap(pose[2] + math.atan2(R[1, 0], R[0, 0]))

    def carried_approach(
        self, world: World, joint: str, fixture: str, start: tuple[float, float, float] | None = None
    ) -> tuple[float, float, float]:
        """Where the part's motion from closed to now takes the base from ``start`` (default
        ``world.approach_pose``, the pose in front of the closed part): the pose to take an open door's
        or drawer's handle from."""
        spec = _joint_spec(world, joint, fixture)
        Rc, tc = self._part_motion(world, joint, np.array([spec.closed]))[0]
        return self._carry_base(*self._compose_inv(Rc, tc), start or world.approach_pose(fixture))

    def _open_starts(self, world: World, joint: str, fixture: str) -> list[tuple[float, float, float]]:
        """Poses to take a closed door's handle from and carry it open: ``world.approach_pose`` shifted by
        each of ``articulation.open_shifts`` m along the closed leaf, away from its hinge (heading kept)."""
        spec = _joint_spec(world, joint, fixture)
        ((h, e),) = _at_joint_values(world, joint, [spec.closed], lambda: leaf_segment(world, fixture))
        lat = (e - h) / max(float(np.linalg.norm(e - h)), 1e-9)
        x, y, yaw = world.approach_pose(fixture)
        shifts = self.pc(world)["articulation"].get("open_shifts", [0.0])
        return [(float(x + s * lat[0]), float(y + s * lat[1]), yaw) for s in map(float, shifts)]

    def open_reach(
        self, world: World, joint: str, fixture: str, site: str, value: float
    ) -> list[tuple[tuple[float, float, float], float | None]]:
        """Per start of :meth:`_open_starts`: how far (radians from closed) the door carried open from it
        towards ``value`` goes before the base would meet a neighbour or a wall, its poses along the
        carry (``articulation.waypoints`` of them) checked against the floor plan; None for a start not
        clear of everything but the fixture, or whose arm does not reach the handle with the base standing.
        Kinematic; ``benchmarks/door_starts.py`` counts it over a suite's scenes."""
        m, d = world.m, world.d
        spec = _joint_spec(world, joint, fixture)
        start = float(d.qpos[m.jnt_qposadr[m.joint(joint).id]])
        values = np.linspace(start, value, int(self.pc(world)["articulation"]["waypoints"]) + 1)[1:]
        motions = self._part_motion(world, joint, values)
        point, pre, _, normal = self.handle_target(world, joint, site)
        out: list[tuple[tuple[float, float, float], float | None]] = []
        for pose in self._open_starts(world, joint, fixture):
            if world.base_collides(*pose) not in (None, fixture) or not self._reaches(
                world, [(pre, -normal), (point, -normal)], pose
            ):
                out.append((pose, None))
                continue
            went = 0.0
            for v, (R, t) in zip(values, motions, strict=True):
                if world.base_collides(*self._carry_base(R, t, pose)) not in (None, fixture):
                    break
                went = abs(v - spec.closed)
            out.append((pose, went))
        return out

    def _close_starts(self, world: World, joint: str, fixture: str, site: str) -> list[tuple[float, float, float]]:
        """:meth:`_open_starts`, the one :meth:`_open_stance` opens the door from first (worked out with the
        door closed, kinematically): the close takes the handle where the open's carry left the base.
        The approach pose first, for a door opened from a start aside, drove the base to the pose that
        the door's motion gives from there, by the neighbour, and it stopped 0.32 m short (bench seed 12's
        cabinet)."""
        spec = _joint_spec(world, joint, fixture)
        starts = self._open_starts(world, joint, fixture)
        (chosen,) = _at_joint_values(
            world, joint, [spec.closed], lambda: self._open_stance(world, joint, fixture, site, spec.open)
        )
        return starts if chosen is None else [chosen] + [p for p in starts if p != chosen]

    def _open_stance(
        self, world: World, joint: str, fixture: str, site: str, value: float
    ) -> tuple[float, float, float] | None:
        """Of :meth:`open_reach`'s starts, the one from which the door goes furthest (the first of equals);
        None where that is the approach pose itself, or where from there it goes ``articulation.open_far``
        of the travel (a take from a start 0.15 m aside missed the handle twice where the approach pose's
        went to 1.4 rad: the test kitchen).

        Carried from the approach pose, a door hinged on a neighbour's side stops where the base, going
        round the hinge, would meet that neighbour: the fridge's at 0.77 of 1.6 rad by the colour changer
        (Table 4 pickup_deliver-000), its leaf then across the front, hiding the bowl inside from every
        clear pose and 1.3 m from the nearest. How often, over the Table 4 suite's scenes:
        ``benchmarks/door_starts.py`` (docs/BENCHMARKS.md, session 24)."""
        spec = _joint_spec(world, joint, fixture)
        reach = self.open_reach(world, joint, fixture, site, value)
        far = float(self.pc(world)["articulation"]["open_far"]) * abs(spec.open - spec.closed)
        return self.pick_start(reach, far)

    @staticmethod
    def pick_start(
        reach: list[tuple[tuple[float, float, float], float | None]], far: float
    ) -> tuple[float, float, float] | None:
        """:meth:`_open_stance`'s choice among :meth:`open_reach`'s ``reach``: None where the approach pose
        (the first) goes ``far`` radians, else the start that goes furthest (None where that is the first)."""
        first = reach[0][1]
        if first is not None and first >= far:
            return None  # from the approach pose far enough: as before
        best = max(range(len(reach)), key=lambda k: (reach[k][1] if reach[k][1] is not None else -1.0, -k))
        return None if best == 0 or reach[best][1] is None else reach[best][0]

    def actuate(
        self,
        world: World,
        joint: str,
        value: float,
        site: str,
        pushed: bool = False,
        push_only: bool = False,
        unshifted: bool = False,
    ) -> None:
        """Grasp the handle at ``site`` and follow it while ``joint`` goes to ``value``.

        A door or drawer carries the robot with it: the base moves with the part's rigid motion
        (an orbit about the hinge axis, a shift along the slide), so the handle keeps its pose in
        the base frame while the arm holds it; a lever (horizontal axis) is followed by the arm.
        Closing starts from where that motion puts the robot for the part's angle now; where no pose
        near that is clear, the arm first pushes the leaf shut (or part of the way, then ``pushed``:
        the rest carried). ``push_only``: pushed shut so, or not at all (a closing whose handle the fingers
        did not take).
        """
        ac = self.pc(world)["articulation"]
        m, d = world.m, world.d
        if world.held is not None:
            raise Failure("AlreadyHoldingObject", f"the hand holds the {world.held}; it cannot take the handle")
        jid = m.joint(joint).id
        adr = m.jnt_qposadr[jid]
        fixture = next(n for n, fx in world.env.fixtures.items() if joint.startswith(fx.naming_prefix))
        fx = world.env.fixtures[fixture]
        spec = fx.joint_specs_local[joint.removeprefix(fx.naming_prefix)]
        home = world.base_pose()
        start = float(d.qpos[adr])
        slide = m.jnt_type[jid] == mujoco.mjtJoint.mjJNT_SLIDE
        swing = abs(float(d.xaxis[jid][2])) > 0.9  # a door (vertical hinge)
        opening = abs(value - spec.closed) > abs(start - spec.closed)
        # a small door (the fuse box's) is opened and closed by the arm alone, the base standing clear of
        # its sweep. It is pushed shut, the closed fingertips on its handle: carried from fully open, the
        # pose beside the leaf was in the wall (seeds 0, 57: "no collision-free way there"), and the open
        # hand round the free edge took the handle with one pad (the spec scene)
        arm_only = swing and fixture in ac.get("arm_only", [])
        carries = (slide or swing) and not arm_only
        push = not opening and (slide or arm_only)
        final, standing = value, False  # where the joint is to end; the base already at a stance
        orbit = None
        if push_only and abs(start - spec.closed) <= 0.02:
            return  # letting go after the tries swung it shut
        if carries and abs(start - spec.closed) > 0.02:  # the pose the part's motion took the robot to
            # the pose the part's motion took the base to from the start it was opened from (one of
            # ``_open_starts``): the first whose pose, or one near it, is clear
            carried, orbit = None, None
            for begin in self._close_starts(world, joint, fixture, site) if swing else [None]:
                near = self.carried_approach(world, joint, fixture, begin)
                carried = carried or near
                orbit = None if push_only else self._stance(world, near, fixture, strict=True)
                if orbit is not None:
                    break
            if orbit is None and swing and not opening and not pushed:
                # nowhere clear near the pose the door's motion gives to take its handle (a door that
                # stood open from the start, its leaf beside a neighbour: the pose is in that or the
                # wall; the microwave and cabinet of the spec scene, seeds 52, 85, 99): the arm pushes
                # the leaf shut as the fuse box's, from a stance clear of its sweep, or as far along as
                # a stance reaches, and the rest is carried
                for frac in map(float, ac["push_fractions"]):
                    v = value if frac >= 1.0 else start + (value - start) * frac
                    if self._reach_stance(world, fixture, joint, site, v):
                        arm_only, carries, push, value, standing = True, False, True, v, True
                        break
                else:
                    if push_only:
                        if abs(start - spec.closed) <= abs(spec.open - spec.closed) / 3:
                            return  # letting go after the tries swung it shut (as far as ``state`` counts)
                        raise Failure(
                            "TargetOutOfRange",
                            f"the gripper could not take {site} (no two-finger hold), and no clear pose pushes it shut",
                        )
            orbit = carried if orbit is None else orbit  # none clear: that pose itself
        shifted = None
        if carries and swing and opening and not unshifted and abs(start - spec.closed) <= 0.02:
            shifted = self._open_stance(world, joint, fixture, site, value)
            if shifted is not None:  # a start from which the carried door opens further
                self._go(world, shifted)
        if carries and orbit is not None:  # stand where the part's motion took the robot
            for wp in reversed(self._door_route(world, fixture, home, orbit)):
                self._go(world, wp)
            self._drive(world, orbit)
        body = int(m.jnt_bodyid[jid])
        if push:
            # a drawer is pushed shut, the closed fingertips against its knob: it slides freely, and it
            # slid away from the open fingers coming to take the knob
            if arm_only:  # from a stance clear of the leaf's sweep, the hand round its free edge
                if not standing and not self._reach_stance(world, fixture, joint, site, value):
                    raise Failure(
                        "TargetInaccessible", f"no clear pose in front of the {fixture} reaches {site} along its path"
                    )
                self._gripper(world, close=True)
                point, pre, R0, normal = self.handle_target(world, joint, site)
                for wp in reversed(self._round_leaf(world, fixture, pre)):
                    self.move_grip(world, wp, R0)
            point, pre, R0, normal = self.handle_target(world, joint, site)
            point = point + normal * ac["depth"]  # on the knob's face, not in it
            self._plan(world, point, -normal, site)
            self._plan(world, pre, -normal, f"before {site}")
            self._gripper(world, close=True)
            self._joint_reach(world, pre, -normal, f"before {site}", fingers=R0[:, 0])
            self._joint_reach(
                world,
                point,
                -normal,
                site,
                speed=self.pc(world)["arm"]["joint_approach_speed"],
                fingers=R0[:, 0],
                stop=lambda: self._hand_touches(world, {body}),
            )
        else:
            if not carries and not self._reach_stance(world, fixture, joint, site, value):  # lever, small door
                raise Failure(
                    "TargetInaccessible", f"no clear pose in front of the {fixture} reaches {site} along its path"
                )
            if arm_only:  # an open leaf's handle: the hand goes round its free edge first
                point, pre, R0, normal = self.handle_target(world, joint, site)
                for wp in reversed(self._round_leaf(world, fixture, pre)):
                    self.move_grip(world, wp, R0)
            for _ in range(max(1, int(ac.get("attempts", 1)))):
                point, pre, R0, normal = self.handle_target(world, joint, site)
                # the lever from the stance, the base standing (where the drive there left it short: rolling)
                roll = carries or not self._reaches(world, [(pre, -normal), (point, -normal)])
                self._plan(world, point, -normal, site, roll=roll)
                self._plan(world, pre, -normal, f"before {site}", roll=roll)
                if self._take(world, {body}, point, R0, site, pre, axis=-normal, finish=slide, roll=roll):
                    break
                self._grip = -1.0  # open and back off to the pre-grasp pose, then the same approach again
                g, _ = self._grip_pose(world)
                self.move_grip(world, g + normal * ac["pre_distance"], R0)
            else:
                self._let_go(world, R0, normal, np.array(home[:2]))
                if shifted is not None:  # not taken from the start aside: from the approach pose, as before
                    self._go(world, free_near(world, home))
                    self.actuate(world, joint, value, site, unshifted=True)
                    return
                if carries and swing and not opening and not pushed:
                    # one pad on the handle pushed the free leaf away, each try further open (cabinet
                    # seed 9: -1.35 to -1.63 rad); the arm pushes it shut instead, from a stance clear
                    # of its sweep (as a door open from the start), from where the tries left it
                    self.actuate(world, joint, value, site, push_only=True)
                    return
                raise Failure("TargetOutOfRange", f"the gripper could not take {site} (no two-finger hold)")
            self._weld(world, body, torque=False)  # assist: only after the two-finger hold
        self._moving = int(adr)
        g0, Rg0 = self._grip_pose(world)
        if push and arm_only:  # the fingertips lead the handle along its arc, pushing it
            g0 = g0 - normal * float(ac["push_lead"])
        b0 = world.base_pose()
        q_hold = world.d.qpos[world._arm_qadr].copy()
        torso = self._torso(world)
        values = np.linspace(start, value, int(ac["waypoints"]) + 1)
        enough = float(ac["stop_past"]) * abs(spec.open - spec.closed)
        past = float(ac["lag_open"]) * abs(spec.open - spec.closed)
        clear_before = True
        for v, (R, t) in zip(values[1:], self._part_motion(world, joint, values)[1:], strict=True):
            if carries:  # the base carries the arm along with the part; the arm keeps its posture
                base = self._carry_base(R, t, b0)
                hit = world.base_collides(*base)
                clear = hit is None or hit == fixture
                if hit == "wall" or (opening and not clear and clear_before and abs(v - spec.closed) > enough):
                    # stop here: at a wall; where the base, clear so far, would meet a neighbour once
                    # the part is well open (carried on into it, the base presses on its side and the
                    # door still opens, but close's drive back to that pose stalls there: fridge seed
                    # 1 at 90 degrees, by the time machine). A base already pressing on a neighbour
                    # goes on: further round it comes clear again (cabinet seed 2 stopped at -0.77
                    # against the time machine could not be taken again; carried on it closed).
                    # (Tried in session 15: the arm alone following on from a base that stays took
                    # the door further, round the base, and the way back out of the leaf then swung
                    # it shut to under a third open: cabinet seed 0, 8 waypoints.)
                    break
                self._track_base(world, base, q_hold, torso, ac["max_steps"])
                clear_before = clear
                lag = math.dist(world.base_pose()[:2], base[:2])
                if opening and lag > ac["lag_stop"] and abs(float(d.qpos[adr]) - spec.closed) > past:
                    # the base stopped by a neighbour, the door open past its threshold: let go here. The arm
                    # took the cabinet door on to 1.15 rad with the base stalled against the counter beside
                    # it 0.49 m off its pose (1.24 rad once let go); the pose the door's motion gives for
                    # that was deep in the counter and close's drive there stopped 0.44 m short (seed 55;
                    # 86 by the sink)
                    break
            else:
                # a door's handle turns with its leaf: the hand turns with it (held as taken, the bar
                # jammed against the palm and the hand lagged 10-15 cm behind the arc); a lever's tip
                # only climbs a few centimetres
                turn = (R @ Rg0[:, 2], R @ Rg0[:, 0]) if swing else (None, None)
                try:
                    self._joint_reach(world, R @ g0 + t, turn[0], f"{site} on its arc", roll=False, fingers=turn[1])
                except Failure:
                    break  # the handle has left the reach: let go here
        self.hold(world, 4)
        if self._moving in world.joint_targets:  # the detent takes the lever where the hand left it
            world.joint_targets[self._moving] = float(d.qpos[adr])
        self._moving = None
        self._unweld(world)
        self._gripper(world, close=False)
        _, Rg = self._grip_pose(world)
        g, _ = self._grip_pose(world)
        self.move_grip(world, g - Rg[:, 2] * ac["pre_distance"], Rg, torso=torso)
        if swing and not carries:  # round the leaf's free edge to the base's side of it
            for wp in self._round_leaf(world, fixture, self._grip_pose(world)[0]):
                self.move_grip(world, wp, Rg, torso=torso)
        self.go_carry(world)
        if carries:  # back off the leaf, then back where it started (or as near as the door leaves room)
            for wp in self._door_route(world, fixture, home, world.base_pose()):
                self._go(world, wp)
            self._go(world, free_near(world, home))
        if value != final:  # pushed part of the way: the rest carried, from the pose for the angle now
            self.actuate(world, joint, final, site, pushed=True)
            return
        if arm_only and swing:
            # from the stance the arm worked at back where it started (or as near as the leaf leaves
            # room), as a carried door's base goes back: the microwave opened from a stance turned 30
            # degrees off its front, and the side grasp of the bread inside from there slipped
            self._go(world, free_near(world, home))
        self._check_joint(world, joint, start, value)

    def _stance(
        self, world: World, pose: tuple[float, float, float], fixture: str, strict: bool = False
    ) -> tuple[float, float, float] | None:
        """``pose``, or the nearest pose behind or beside it (its own frame, up to ``stance_shift``) where
        the base's real footprint is clear of walls, other fixtures and their open leaves (with none:
        ``pose``, or None with ``strict``; the pose
        the part's own motion gives stands beside its leaf by design: counted, it moved cabinet seed
        3's base 6 cm off a pose that took the handle, and the grasp then failed).

        An open door takes the base round with it, into a neighbour's side if the leaf swings that way
        (the base presses on it and the door still opens); driving back to that pose to close it then
        stalls against the neighbour ("the base stopped 0.47 m short": fridge seed 1, by the time
        machine). The arm takes the handle from a few centimetres further off."""
        yaw = pose[2]
        collides = footprint_check(world, yaw, [d for d in door_segments(world) if d[0] != fixture])

        def clear(x: float, y: float) -> bool:
            return collides(x, y) in (None, fixture) and footprint_overlap(world, x, y, yaw, skip=fixture) == 0

        if clear(pose[0], pose[1]):
            return pose
        far, c, s = float(self.pc(world)["articulation"]["stance_shift"]), math.cos(yaw), math.sin(yaw)
        grid = np.arange(-far, far + 1e-9, 0.03)
        shifts = sorted(
            ((b, q) for b in grid if b >= 0 for q in grid if math.hypot(b, q) <= far), key=lambda t: math.hypot(*t)
        )
        for back, side in shifts:
            x, y = pose[0] - back * c - side * s, pose[1] - back * s + side * c
            if clear(x, y):
                return (float(x), float(y), yaw)
        return None if strict else pose

    def _reaches(
        self,
        world: World,
        targets: list[tuple[np.ndarray, np.ndarray]],
        pose: tuple | None = None,
        roll: tuple[float, float] = (0.0, 0.0),
    ) -> bool:
        """Whether the arm's IK reaches every (point, axis) of ``targets`` in turn with the base standing
        at ``pose`` (default: where it is), rolling it along its heading within ``roll`` (default: not).
        Kinematic; the state is put back."""
        m, d = world.m, world.d
        q0 = d.qpos.copy()
        try:
            if pose is not None:
                world.set_base_pose(*pose)
            return all(world.arm.solve(p, a, roll=roll).ok(world.arm.tolerance) for p, a in targets)
        finally:
            d.qpos[:] = q0
            mujoco.mj_kinematics(m, d)

    def _reach_stance(self, world: World, fixture: str, joint: str, site: str, value: float) -> bool:
        """Drive to a pose the arm takes the handle at ``site`` from and follows it to ``joint`` at
        ``value``, the base standing: True when there is one (the pose now, or the nearest to
        ``world.approach_pose`` within ``reach_stance`` m, turned to face the handle, whose footprint is
        clear of walls, fixtures and open leaves and whose line to the handle crosses no leaf); False
        when there is none.

        The fuse box's door, carried open against a neighbour, stops near 1 rad; its leaf then stands
        where the base stood, the return off it (``free_near``) leaves the base 0.39 m further back,
        and the IK's roll forward to the lever ran the base into the leaf: 4 of 5 lever throws failed
        ("the gripper could not take fuse_box_lever_site"), the hand 0.3 m short. A stance that only
        took it, 0.93 m off, could not lift it along its arc (2 cm short at a third of the way)."""
        point, pre, _, normal = self.handle_target(world, joint, site)
        start = float(world.d.qpos[world.m.jnt_qposadr[world.m.joint(joint).id]])
        door = joint == world.env.fixtures[fixture].name_of("door_hinge")
        values = np.linspace(start, value, 7 if door else 4)[1:]
        (_, Rb0), *arc = self._site_path(world, joint, np.append(start, values), site)
        depth = float(self.pc(world)["articulation"]["depth"])
        targets = [(pre, -normal), (point, -normal)] + [
            (p - normal * depth, -(Rb @ Rb0.T @ normal) if door else None) for p, Rb in arc
        ]
        aim = np.mean([point] + [p for p, _ in arc], axis=0)  # the base faces the middle of the way
        doors = door_segments(world)
        # a door the arm follows: the handle is on its leaf (not in the way), and the base stays clear
        # of the leaf wherever it swings
        others = [dr for dr in doors if not (door and dr[0] == fixture)]
        sweep = others + (self._leaf_sweep(world, joint, fixture, np.append(values, start)) if door else [])
        here = world.base_pose()

        def sight(x: float, y: float) -> bool:  # the arm's way to the handle passes no leaf
            return all(_segment_distance(np.array([x, y]), point[:2], a, b) > 0.03 for _, a, b in others)

        if (
            sight(*here[:2])
            and footprint_check(world, here[2], sweep)(*here[:2]) is None
            and self._reaches(world, targets)
        ):
            return True
        for x, y in self._stance_spots(world, fixture, aim):
            yaw = math.atan2(aim[1] - y, aim[0] - x)
            if footprint_check(world, yaw, sweep)(x, y) is not None or footprint_overlap(world, x, y, yaw) > 0:
                continue
            if sight(x, y) and self._reaches(world, targets, (x, y, yaw)):
                self._go(world, (float(x), float(y), float(yaw)))
                return True
        return False

    def _round_leaf(self, world: World, fixture: str, g: np.ndarray) -> list[np.ndarray]:
        """Grip waypoints from ``g`` beside an open leaf, round its free edge, to the base's side of it
        (none when ``g`` is on that side; reversed, the way from the base's side to ``g``): let go of
        the fuse box's handle at 1.59 rad, the hand went straight back to the carry pose through the
        leaf and swung it to 0.87; to take it again, the joint path to the handle hit the leaf."""
        if not leaf_open(world, fixture):
            return []
        a, b = leaf_segment(world, fixture)
        along = (b - a) / max(float(np.linalg.norm(b - a)), 1e-9)
        n = np.array([-along[1], along[0]])
        base = np.array(world.base_pose()[:2])
        if (base - a) @ n < 0:
            n = -n  # towards the base's side
        if (g[:2] - a) @ n >= 0:
            return []
        past = b + along * 0.12
        return [np.array([*(past - n * 0.08), g[2]]), np.array([*(past + n * 0.1), g[2]])]

    @staticmethod
    def _leaf_sweep(
        world: World, joint: str, fixture: str, values: np.ndarray
    ) -> list[tuple[str, np.ndarray, np.ndarray]]:
        """The door's leaf (hinge to free edge, as ``door_segments``) at each of ``values``; kinematic."""
        return _at_joint_values(world, joint, values, lambda: (fixture, *leaf_segment(world, fixture)))

    def _door_route(self, world: World, fixture: str, home: tuple, here: tuple) -> list[tuple[float, float, float]]:
        """Waypoints from ``here`` (beside an open door's leaf, where the door took the robot) to in
        front of ``home``: back off, along the leaf past its free edge, round it, then a straight run
        in along home's heading (the leaf stays beside that run). A drawer only needs the run."""
        ac = self.pc(world)["articulation"]
        x, y, yaw = here
        route = []
        leaves = [(a, b) for name, a, b in door_segments(world) if name == fixture]
        if leaves:
            a, b = leaves[0]
            along = (b - a) / max(float(np.linalg.norm(b - a)), 1e-9)
            back = (x - ac["back_off"] * math.cos(yaw), y - ac["back_off"] * math.sin(yaw), yaw)
            route.append(back)
            # along the leaf, keeping the heading, until past its free edge: cutting across to round
            # it, turning on the way, the carried arm swept the free edge and swung the door shut by
            # a fifth of a radian (fridge seed 1)
            past = float(np.dot(b - np.array(back[:2]), along)) + ac["pass_edge"]
            if past > 0:
                route.append((back[0] + along[0] * past, back[1] + along[1] * past, yaw))
            tip = b + along * ac["round_edge"]
            route.append((float(tip[0]), float(tip[1]), home[2]))
        run = ac["approach_run"]
        route.append((home[0] - run * math.cos(home[2]), home[1] - run * math.sin(home[2]), home[2]))
        return route

    def _go(self, world: World, pose: tuple) -> None:
        """Drive to a designed waypoint, as far as physics lets the base: round the open leaves where the
        floor plan has a way (a straight run from beside the leaf to round its free edge clipped the
        fridge's leaf and swung it from -0.77 to -0.58 rad: fridge seed 1), else straight."""
        try:
            path = plan_path(world, world.base_pose(), pose)
            self._drive(world, pose, strict=False, plan=path is not None, path=path)
        except Failure:
            pass

    def _track_base(self, world: World, pose: tuple, q: np.ndarray, torso: float, max_steps: int) -> None:
        """Drive the base to ``pose`` with the arm held at posture ``q``."""
        bc = self.pc(world)["base"]
        for _ in range(max_steps):
            x, y, yaw = world.base_pose()
            e = _rz(-yaw)[:2, :2] @ np.array([pose[0] - x, pose[1] - y])
            ey = _wrap(pose[2] - yaw)
            if np.linalg.norm(e) < self.pc(world)["articulation"]["tolerance"] and abs(ey) < bc["yaw_tolerance"]:
                break
            w = float(np.clip(bc["kp_yaw"] * ey, -bc["max_turn"], bc["max_turn"]))
            base = np.array([*np.clip(bc["kp"] * e, -bc["arm_speed"], bc["arm_speed"]), w])
            self.step(world, arm=np.zeros(6), torso=torso, base=base, arm_q=q)

    @staticmethod
    def _compose_inv(R: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return R.T, -R.T @ t

    def _let_go(self, world: World, R: np.ndarray, normal: np.ndarray, home: np.ndarray) -> None:
        self._grip = -1.0
        g, _ = self._grip_pose(world)
        self.move_grip(world, g + normal * self.pc(world)["articulation"]["pre_distance"], R)
        self.go_carry(world, home)

    def _check_joint(self, world: World, joint: str, start: float, value: float) -> None:
        """The joint must have gone past its threshold (a third of its travel, as ``state.is_open``)."""
        q = float(world.d.joint(joint).qpos[0])
        fixture = next(n for n, fx in world.env.fixtures.items() if joint.startswith(fx.naming_prefix))
        fx = world.env.fixtures[fixture]
        local = joint.removeprefix(fx.naming_prefix)
        spec = fx.joint_specs_local[local]
        third = abs(spec.open - spec.closed) / 3
        want_open = abs(value - spec.closed) > abs(value - spec.open)
        reached = abs(q - spec.closed) > third if want_open else abs(q - spec.closed) <= third
        if local == "lever_hinge":
            mid = (spec.open + spec.closed) / 2
            reached = (q > mid) == (value > mid)
        if not reached:
            raise Failure("TargetInaccessible", f"the {fixture} did not follow ({q:.2f} of {value:.2f}): blocked")

    def press(self, world: World, joint: str, travel: float, site: str) -> None:
        """Push the button at ``site`` with the closed fingertips until its joint ``joint`` travels."""
        tc = self.pc(world)["toggle"]
        m, d = world.m, world.d
        home = np.array(world.base_pose()[:2])
        # along the button's travel (its slide axis, pressed in at +): from a stance turned 28 degrees
        # off it, a push along the heading slid the fingertips off the green button (seed 29)
        travel_axis = np.array(d.xaxis[m.joint(joint).id], dtype=float)
        travel_axis[2] = 0.0
        along = float(np.linalg.norm(travel_axis)) > 0.9

        def push_axis() -> np.ndarray:
            return travel_axis / np.linalg.norm(travel_axis) if along else facing(world)

        f = push_axis()
        target = d.site(site).xpos.copy()
        fixture = next(n for n, fx in world.env.fixtures.items() if joint.startswith(fx.naming_prefix))
        own = {int(world.env.fixture_body_ids[fixture])}

        def reachable() -> bool:  # the IK (rolling the base) reaches the button and the point before it
            try:
                self._plan(world, target, f, site)
                self._plan(world, target - f * tc["pre_distance"], f, f"before {site}")
            except Failure:
                return False
            return True

        # from a stance where the arm reaching it meets no neighbour, or, where the base stopped short
        # (seed 0: 2 cm out of reach of the red button), one it reaches it from
        if (self._posture_hits(world, target, f, site, None, ignore=own) or not reachable()) and self._press_stance(
            world, fixture, joint, site
        ):
            f = push_axis()
        self._plan(world, target, f, site)
        jadr = m.jnt_qposadr[m.joint(joint).id]
        self._grip = 1.0
        pre = target - f * tc["pre_distance"]
        self._joint_reach(world, pre, f, f"before {site}")
        pressed = [0.0]
        button = {int(m.jnt_bodyid[m.joint(joint).id])}
        touched = [False]

        def done() -> bool:  # the joint has travelled, or the fingertips are on the button itself
            pressed[0] = max(pressed[0], float(d.qpos[jadr]))
            touched[0] = touched[0] or self._hand_touches(world, button)
            return pressed[0] >= tc["travel_fraction"] * travel

        # straight in, in legs: one joint path from before the button to past it arced 3 cm up and 2 cm
        # aside, and a finger met the panel beside the green button (seed 24)
        for k, p in enumerate(self._legs(world, pre, target + f * tc["push"])):
            if done():
                break
            try:
                self._joint_reach(world, p, f, site, roll=False, speed=tc["joint_speed"], stop=done)
            except Failure:
                if k == 0:
                    self._joint_reach(world, target, f, site, roll=False, speed=tc["joint_speed"], stop=done)
                break
        self.hold(world, 2)
        done()
        self.move_grip(world, self._grip_pose(world)[0] - f * tc["pre_distance"], self._grip_pose(world)[1])
        self.go_carry(world, home)
        if pressed[0] < tc["travel_fraction"] * travel and not touched[0]:
            raise Failure("TargetOutOfRange", f"the fingertip did not push {site} in ({pressed[0]:.3f} m)")

    def reach(
        self, world: World, point: np.ndarray, label: str, axis: np.ndarray | None = None, fixture: str | None = None
    ) -> None:
        """Send the gripper to ``point``: touch a switch (closed fingertips), or hold the held object over
        it. A switch out of reach where the base stands (``fixture`` given) is touched from a stance in
        front of it (``_switch_stance``), the hand along the base's new heading."""
        tc = self.pc(world)["toggle"]
        home = np.array(world.base_pose()[:2])
        held = world.held
        if held is not None and axis is not None and axis[2] < -0.9:  # pour / fill / clean: held object over it
            off = self._offset(world, held)
            R = self._hold_R(world)
            goal = point - off
            # the hand as it holds the object: level for one taken from the side (planned pointing down,
            # the OSC could not turn the level hand to that posture: cup_2 "did not get over the sink")
            roll, torso, q_arm, _ = self._plan(world, goal, self._hold_axis(world), label)
            self._posture(world, q_arm)
            self.move_grip(world, goal + np.array([0.0, 0.0, 0.05]), R, torso=torso, roll=roll)
            self.move_grip(world, goal, R, torso=torso)
            self.hold(world, tc["hold_steps"])
            p = st.object_pos(world, held)
            ok = np.linalg.norm((p - point)[:2]) < tc["over_tolerance"] and abs(p[2] - point[2]) < tc["over_tolerance"]
            self.go_carry(world, home)
            if not ok:
                raise Failure("TargetOutOfRange", f"the {held} did not get {label}")
            return
        z = axis if axis is not None else facing(world)
        site = point  # the switch itself: a touch near it counts
        standing = False  # the arm reaches the point before the switch and the switch, the base standing
        if fixture is not None:
            # the lamp in a corner slot: the IK rolled the base back 2 cm for the point before its pole,
            # and the pole was then 2-6 cm out of reach (Table 4 toggle_device-002, -020, -024, -026):
            # from where the base stands, or else a stance, with no roll; either with ``toggle.push``
            # to spare past the switch (the base, standing, still drifted 1-3 cm under the arm's swing).
            # A touch counts within ``toggle.touch_radius`` of the switch: the pole may be touched up to
            # ``toggle.switch_rise`` above it (the arm reaches further out higher up)
            rises = np.arange(0.0, float(tc["switch_rise"]) + 1e-9, 0.03)

            def aim(margin: float) -> np.ndarray | None:  # the lowest point on the pole reached standing
                for dz in rises:
                    p = site + np.array([0.0, 0.0, float(dz)])
                    if self._reaches(world, [(p - z * tc["pre_distance"], z), (p + z * margin, z)]):
                        return p
                return None

            found = aim(tc["push"])
            if found is None and self._switch_stance(world, fixture, site, label, past=tc["push"]):
                axis = z = facing(world)  # as the base stopped there (the roll as before if it is short)
                found = aim(tc["push"])
            if found is None:  # nowhere with the margin (the base cannot get nearer): without it
                found = aim(0.0)
            standing = found is not None
            point = site if found is None else found
        self._plan(world, point, axis, label, roll=not standing)
        self._grip = 1.0
        self._joint_reach(world, point - z * tc["pre_distance"], axis, f"before {label}", roll=not standing)
        touched = [False]

        def touch() -> bool:  # the fingertips on the switch's fixture (a contact near the point)
            touched[0] = touched[0] or self._hand_contact_near(world, site, tc["touch_radius"])
            return touched[0]

        self._joint_reach(world, point, axis, label, roll=False, speed=tc["joint_speed"], stop=touch)
        err = float(np.linalg.norm(self._grip_pose(world)[0] - point))
        g, Rg = self._grip_pose(world)
        self.move_grip(world, g - z * tc["pre_distance"], Rg)
        self.go_carry(world, home)
        if not touched[0] and err > world.arm.tolerance * 2:
            raise Failure("TargetOutOfRange", f"the fingertip did not get to {label} ({err:.2f} m short)")

    def _hand_touches(self, world: World, bodies: set[int]) -> bool:
        m, d = world.m, world.d
        hand = self._ctx(world)["hand_bodies"]
        for i in range(d.ncon):
            b1, b2 = int(m.geom_bodyid[d.contact[i].geom1]), int(m.geom_bodyid[d.contact[i].geom2])
            if (b1 in hand and b2 in bodies) or (b2 in hand and b1 in bodies):
                return True
        return False

    def _hand_contact_near(self, world: World, point: np.ndarray, radius: float) -> bool:
        m, d = world.m, world.d
        hand = self._ctx(world)["hand_bodies"]
        for i in range(d.ncon):
            c = d.contact[i]
            b1, b2 = int(m.geom_bodyid[c.geom1]), int(m.geom_bodyid[c.geom2])
            if (b1 in hand) != (b2 in hand) and np.linalg.norm(c.pos - point) < radius:
                return True
        return False


def _yaw_of(R: np.ndarray) -> float:
    R = np.asarray(R).reshape(3, 3)
    return math.atan2(R[1, 0], R[0, 0])


def _upright(up: np.ndarray) -> np.ndarray:
    """The rotation that turns the direction ``up`` onto the vertical, about their common normal."""
    v = np.cross(up, np.array([0.0, 0.0, 1.0]))
    s = float(np.linalg.norm(v))
    return _rot_vec(v / s * math.atan2(s, float(up[2]))) if s > 1e-9 else np.eye(3)


def _rot_vec(v: np.ndarray) -> np.ndarray:
    """Rotation matrix of an axis-angle vector."""
    ang = float(np.linalg.norm(v))
    if ang < 1e-9:
        return np.eye(3)
    q = np.zeros(4)
    mujoco.mju_axisAngle2Quat(q, v / ang, ang)
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, q)
    return R.reshape(3, 3)
