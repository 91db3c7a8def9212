"""World state read back from MuJoCo, and the device state machine.

Every predicate comes from simulator state: open/closed from joint qpos, inside/on/under from
body positions against the fixtures' ``inside``/``surface`` sites and the cups' geometry,
holding from the attachment the grasp made plus the object's distance to the grip site,
colour from the visual geoms' rgba, the lamp from its bulb's emission, power from the fuse
box lever's qpos. What MuJoCo cannot hold (heated, chilled, repaired, broken, dirty,
cleaned, filled) lives in :class:`DeviceStates`, changed only by simulated events (a device
run, a fill at the sink) through the ``on_*`` functions below.

``predicates(world)`` returns the full state as a sorted list of tuples such as
``("open", "fridge")``, ``("inside", "milk", "fridge")``, ``("holding", "mug")``,
``("heated", "bread")``, ``("colour", "apple", "red")``, ``("powered",)``, ``("on", "lamp")``,
``("robot_at", "table")``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from sim.fixtures import CONTAINERS
from sim.objects import instance_symbol

if TYPE_CHECKING:  # pragma: no cover
    from sim.world import World

Predicate = tuple[str, ...]
STATUS_FLAGS = ("heated", "chilled", "repaired", "broken", "dirty", "cleaned", "filled")


@dataclass
class DeviceStates:
    """Per-object statuses that physics does not model; changed only by device events."""

    flags: dict[str, set[str]] = field(default_factory=dict)

    def has(self, obj: str, flag: str) -> bool:
        return flag in self.flags.get(obj, set())

    def set(self, obj: str, flag: str, value: bool = True) -> None:
        s = self.flags.setdefault(obj, set())
        (s.add if value else s.discard)(flag)


# -- geometry --------------------------------------------------------------------------------
@dataclass(frozen=True)
class Region:
    """A box in the world: centre, rotation (columns are the box axes) and half-extents."""

    centre: np.ndarray
    rot: np.ndarray
    half: np.ndarray

    def local(self, p: np.ndarray) -> np.ndarray:
        return self.rot.T @ (np.asarray(p) - self.centre)

    def contains(self, p: np.ndarray, margin: float = 0.0) -> bool:
        return bool(np.all(np.abs(self.local(p)) <= self.half + margin))

    def to_world(self, local: np.ndarray) -> np.ndarray:
        return self.centre + self.rot @ np.asarray(local)

    @property
    def bottom_z(self) -> float:
        return float(self.centre[2] - self.half[2])


def site_region(m: mujoco.MjModel, d: mujoco.MjData, site: str) -> Region:
    sid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, site)
    return Region(d.site_xpos[sid].copy(), d.site_xmat[sid].reshape(3, 3).copy(), m.site_size[sid].copy())


def fixture_region(world: World, fixture: str) -> Region | None:
    """The placement region of a fixture: its ``inside`` site for containers, else ``surface``."""
    fx = world.env.fixtures.get(fixture)
    if fx is None:
        return None
    for local in ("inside", "surface"):
        if local in fx.site_names:
            return site_region(world.m, world.d, fx.name_of(local))
    return None


def object_pos(world: World, obj: str) -> np.ndarray:
    return world.d.xpos[world.env.movable_body_ids[obj]].copy()


@dataclass(frozen=True)
class Extent:
    radius: float
    bottom: float  # offset of the bottom below the frame (negative)
    top: float

    @property
    def height(self) -> float:
        return self.top - self.bottom


def object_extent(world: World, obj: str) -> Extent:
    o = world.env.movables[obj]
    return Extent(float(o.horizontal_radius), float(o.bottom_offset[2]), float(o.top_offset[2]))


# -- relations -----------------------------------------------------------------------------
def is_open(world: World, fixture: str) -> bool | None:
    """Open when the door/drawer joint is past a third of its travel; None for non-openables."""
    fx = world.env.fixtures[fixture]
    for local in ("door_hinge", "tray_slide"):
        if local in fx.joint_specs_local:
            spec = fx.joint_specs_local[local]
            q = float(world.d.joint(fx.name_of(local)).qpos[0])
            return abs(q - spec.closed) > abs(spec.open - spec.closed) / 3
    return None


def _object_samples(world: World, obj: str) -> np.ndarray:
    """Points on an object's bounding cylinder: centre line and a ring of 8, at bottom, middle, top."""
    p = object_pos(world, obj)
    e = object_extent(world, obj)
    ring = [np.zeros(2)] + [e.radius * np.array([np.cos(a), np.sin(a)]) for a in np.linspace(0, 2 * np.pi, 8, False)]
    out = []
    for dz in (e.bottom + 0.005, (e.bottom + e.top) / 2, e.top - 0.005):
        for r in ring:
            out.append([p[0] + r[0], p[1] + r[1], p[2] + dz])
    return np.array(out)


def door_blockers(world: World, fixture: str, closing: bool = False) -> list[str]:
    """Movable objects in the volume a fixture's door sweeps (ground truth from the door geom).

    Opening: the arc from closed to fully open, checked while the door is closed. Closing: the
    arc from the door's angle now back to closed (an object left in the doorway, or sticking out
    of the container across the door plane). The held object never blocks.
    """
    fx = world.env.fixtures[fixture]
    if "door_hinge" not in fx.joint_specs_local or bool(is_open(world, fixture)) != closing:
        return []
    m, d = world.m, world.d
    R = d.xmat[world.env.fixture_body_ids[fixture]].reshape(3, 3)
    normal, along = R[:, 0], R[:, 1]  # the closed door's outward normal and its line from the hinge
    spec = fx.joint_specs_local["door_hinge"]
    q = float(d.joint(fx.name_of("door_hinge")).qpos[0])
    angle = abs((q if closing else spec.open) - spec.closed)
    hinge = d.xpos[m.body(fx.name_of("door")).id]
    gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, fx.name_of("door"))
    half = m.geom_size[gid]
    width, z0, z1 = 2 * half[1], d.geom_xpos[gid][2] - half[2], d.geom_xpos[gid][2] + half[2]
    out = []
    for obj in sorted(world.active):
        if obj == world.held:
            continue
        v = _object_samples(world, obj) - hinge
        a, b = v @ normal, v @ along
        ang = np.arctan2(a, b)
        hit = (a >= 0) & (np.hypot(a, b) <= width) & (ang >= 0) & (ang <= angle)
        hit &= (v[:, 2] + hinge[2] >= z0) & (v[:, 2] + hinge[2] <= z1)
        if hit.any():
            out.append(obj)
    return out


def fixture_contacts(world: World) -> set[tuple[str, str]]:
    """Pairs of fixtures whose geoms touch in the state now (robot and objects aside): a layout
    where one stands inside another, or an open door inside a neighbour."""
    m, d = world.m, world.d

    def root(b: int) -> int:
        while m.body_parentid[b] != 0:
            b = m.body_parentid[b]
        return b

    names = {root(world.env.fixture_body_ids[f]): f for f in world.env.fixtures}
    mujoco.mj_forward(m, d)
    pairs = set()
    for c in d.contact[: d.ncon]:
        a, b = root(m.geom_bodyid[c.geom1]), root(m.geom_bodyid[c.geom2])
        if a in names and b in names and a != b:
            pairs.add(tuple(sorted((names[a], names[b]))))
    return pairs


def open_every_part(world: World) -> None:
    """Set every door hinge and drawer slide to its open value (kinematic: no settle, no check)."""
    for fx in world.env.fixtures.values():
        for local in ("door_hinge", "tray_slide"):
            if local in fx.joint_specs_local:
                world.d.joint(fx.name_of(local)).qpos[0] = fx.joint_specs_local[local].open


def drawer_blockers(world: World, fixture: str) -> list[str]:
    """Movable objects in a closed drawer's pull path (in front of its face, as far as it travels)."""
    fx = world.env.fixtures[fixture]
    if "tray_slide" not in fx.joint_specs_local or is_open(world, fixture):
        return []
    m, d = world.m, world.d
    R = d.xmat[world.env.fixture_body_ids[fixture]].reshape(3, 3)
    normal, lateral = R[:, 0], R[:, 1]
    gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, fx.name_of("tray_front"))
    half = m.geom_size[gid]
    face = d.geom_xpos[gid] + normal * half[0]
    travel = fx.joint_specs_local["tray_slide"].open
    out = []
    for obj in sorted(world.active):
        if obj == world.held:
            continue
        v = _object_samples(world, obj) - face
        a, b, z = v @ normal, v @ lateral, v[:, 2]
        if ((a >= 0) & (a <= travel + 0.03) & (np.abs(b) <= half[1]) & (np.abs(z) <= half[2])).any():
            out.append(obj)
    return out


def is_powered(world: World) -> bool:
    fx = world.env.fixtures.get("fuse_box")
    if fx is None:
        return True
    spec = fx.joint_specs_local["lever_hinge"]
    q = float(world.d.joint(fx.name_of("lever_hinge")).qpos[0])
    return q > (spec.open + spec.closed) / 2


def cup_covers(world: World, cup: str, obj: str) -> bool:
    """``obj`` lies under the upside-down ``cup``: inside its wall radius and below its top."""
    if instance_symbol(cup) != "cup" or cup == obj or cup == world.held or obj == world.held:
        return False
    pc, po = object_pos(world, cup), object_pos(world, obj)
    ec, eo = object_extent(world, cup), object_extent(world, obj)
    inner = ec.radius - world.cfg["objects"]["cup"]["t"]
    return (
        float(np.linalg.norm((pc - po)[:2])) < inner
        and po[2] + eo.top <= pc[2] + ec.top + 1e-3
        and po[2] + eo.bottom >= pc[2] + ec.bottom - 0.02
    )


def covering_cup(world: World, obj: str) -> str | None:
    """The cup directly over ``obj`` (of nested cups, the innermost: the narrowest, then by name)."""
    cups = [c for c in world.active if cup_covers(world, c, obj)]
    return min(cups, key=lambda c: (object_extent(world, c).radius, c)) if cups else None


def location_of(world: World, obj: str) -> tuple[str, str] | None:
    """(relation, receptacle) for where ``obj`` rests: ("inside", "fridge"), ("on", "table"), ("on", "plate")."""
    if obj == world.held:
        return None
    return location_at(world, object_pos(world, obj), obj)


def location_at(world: World, p: np.ndarray, obj: str) -> tuple[str, str] | None:
    """:func:`location_of` for ``obj`` were it at ``p`` (its origin there, as it stands now)."""
    e = object_extent(world, obj)
    for other in world.active:  # movable receptacles first: a lemon on a plate on the table is on the plate
        sym = instance_symbol(other)
        if other == obj or other == world.held or sym not in ("bowl", "plate"):
            continue
        q, eq = object_pos(world, other), object_extent(world, other)
        if np.linalg.norm((p - q)[:2]) < eq.radius and 0.0 <= (p[2] + e.bottom) - (q[2] + eq.bottom) < eq.height + 0.03:
            return ("inside" if sym == "bowl" else "on", other)
    for name in world.env.fixtures:
        reg = fixture_region(world, name)
        if reg is not None and reg.contains(p, margin=0.03):
            return ("inside" if name in CONTAINERS else "on", name)
    return None


def is_holding(world: World) -> str | None:
    """The held object: attached by the grasp and still at the gripper."""
    if world.held is None:
        return None
    grip = world.d.site(world.grip_site).xpos
    return world.held if np.linalg.norm(object_pos(world, world.held) - grip) < 0.25 else None


def colour_of(world: World, obj: str) -> str | None:
    """The named colour nearest to the object's visual rgba (None while it keeps a texture)."""
    gids = world.visual_geoms[obj]
    if not gids or world.m.geom_matid[gids[0]] >= 0:
        return world.spec_colour.get(obj)
    rgba = world.m.geom_rgba[gids[0]][:3]
    best, dist = None, 1e9
    for name, c in world.cfg["colours"].items():
        dd = float(np.sum((np.asarray(c[:3]) - rgba) ** 2))
        if dd < dist:
            best, dist = name, dd
    return best


def lamp_on(world: World) -> bool:
    fx = world.env.fixtures.get("lamp")
    if fx is None:
        return False
    mid = mujoco.mj_name2id(world.m, mujoco.mjtObj.mjOBJ_MATERIAL, fx.name_of("bulb"))
    return bool(world.m.mat_emission[mid] > 0)


def water_running(world: World) -> bool:
    fx = world.env.fixtures.get("sink")
    if fx is None:
        return False
    gid = mujoco.mj_name2id(world.m, mujoco.mjtObj.mjOBJ_GEOM, fx.name_of("water_visual"))
    return bool(world.m.geom_rgba[gid][3] > 0)


def predicates(world: World) -> list[Predicate]:
    """The full world state as sorted predicate tuples."""
    out: set[Predicate] = set()
    for name in world.env.fixtures:
        op = is_open(world, name)
        if op is not None:
            out.add(("open", name) if op else ("closed", name))
    if is_powered(world):
        out.add(("powered",))
    if lamp_on(world):
        out.add(("on", "lamp"))
    if water_running(world):
        out.add(("on", "sink"))
    held = is_holding(world)
    if held is not None:
        out.add(("holding", held))
    for obj in sorted(world.active):
        loc = location_of(world, obj)
        if loc is not None:
            out.add((loc[0], obj, loc[1]))
        cup = covering_cup(world, obj)
        if cup is not None:
            out.add(("under", obj, cup))
        colour = colour_of(world, obj)
        if colour is not None:
            out.add(("colour", obj, colour))
        for flag in STATUS_FLAGS:
            if world.devices.has(obj, flag):
                out.add((flag, obj))
    at = world.robot_at()
    if at is not None:
        out.add(("robot_at", at))
    return sorted(out)


# -- device events ---------------------------------------------------------------------------
def contents(world: World, receptacle: str) -> list[str]:
    return sorted(o for o in world.active if (loc := location_of(world, o)) is not None and loc[1] == receptacle)


def run_device(world: World, device: str) -> list[str]:
    """A start-button press on a closed, powered device: heat (microwave) or repair (time machine)."""
    changed = []
    if is_open(world, device):
        return changed
    for obj in contents(world, device):
        if device == "microwave":
            world.devices.set(obj, "heated")
            world.devices.set(obj, "chilled", False)
        elif device == "time_machine":
            world.devices.set(obj, "repaired")
            world.devices.set(obj, "broken", False)
        changed.append(obj)
    return changed


def chill_contents(world: World) -> list[str]:
    """The fridge chills what is inside while it is closed and powered."""
    if "fridge" not in world.env.fixtures or is_open(world, "fridge") or not is_powered(world):
        return []
    out = contents(world, "fridge")
    for obj in out:
        world.devices.set(obj, "chilled")
        world.devices.set(obj, "heated", False)
    return out


def set_colour(world: World, obj: str, colour: str) -> None:
    """Recolour an object visibly: its visual geoms drop their material and take the colour's rgba."""
    rgba = np.asarray(world.cfg["colours"][colour], dtype=float)
    for gid in world.visual_geoms[obj]:
        world.m.geom_matid[gid] = -1
        world.m.geom_rgba[gid] = rgba


def recolour_contents(world: World, colour: str) -> list[str]:
    out = contents(world, "color_changer")
    for obj in out:
        set_colour(world, obj, colour)
    return out


def set_lamp(world: World, on: bool) -> None:
    fx = world.env.fixtures["lamp"]
    m = world.m
    mid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_MATERIAL, fx.name_of("bulb"))
    m.mat_emission[mid] = world.cfg["lamp_on_emission"] if on else 0.0
    m.mat_rgba[mid] = world.cfg["lamp_on_rgba"] if on else world.cfg["lamp_off_rgba"]
    lid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_LIGHT, fx.name_of("light"))
    if lid >= 0:
        m.light_active[lid] = on


def set_water(world: World, on: bool) -> None:
    fx = world.env.fixtures["sink"]
    gid = mujoco.mj_name2id(world.m, mujoco.mjtObj.mjOBJ_GEOM, fx.name_of("water_visual"))
    world.m.geom_rgba[gid] = world.cfg["water_rgba"] if on else (0.3, 0.5, 1.0, 0.0)


def set_display(world: World, device: str, on: bool) -> None:
    fx = world.env.fixtures[device]
    gid = mujoco.mj_name2id(world.m, mujoco.mjtObj.mjOBJ_GEOM, fx.name_of("display_visual"))
    world.m.geom_rgba[gid] = world.cfg["display_on_rgba"] if on else (0.12, 0.12, 0.12, 1.0)


def summary(world: World) -> dict[str, Any]:
    """A JSON-friendly view of the state (for logs and metadata)."""
    return {"predicates": [list(p) for p in predicates(world)], "held": world.held}
