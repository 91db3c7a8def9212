"""Movable objects: robosuite's own meshes where they fit, procedural MJCF for the rest.

robosuite ships bread, can, cereal, milk, lemon and bottle; mug, cup, bowl, plate, apple,
banana, tape and spoon are built here from primitives. The cup is an upside-down cup: a ring
with a closed top and no bottom, so it can cover another object (and a smaller cup), and its foot
on top (what a gripper takes: the 10 cm cup is wider than the fingers open). Colour is
an attribute of the instance, applied to its visual geoms' rgba by :mod:`sim.state`.

Every movable has a free joint; its frame is the centre of its bounding box (the cup's: of its
wall, the foot above it), its
``bottom_site``/``top_site`` give the vertical extent and ``horizontal_radius`` the footprint.
"""

from __future__ import annotations

import math
from typing import Any

from robosuite.models.objects import (
    BottleObject,
    BreadObject,
    CanObject,
    CerealObject,
    LemonObject,
    MilkObject,
    MujocoXMLObject,
)

from sim.fixtures import Mjcf, write_xml

ROBOSUITE_OBJECTS = {
    "bread": BreadObject,
    "can": CanObject,
    "cereal": CerealObject,
    "milk": MilkObject,
    "lemon": LemonObject,
    "bottle": BottleObject,
}

_FREE = [dict(type="free", damping="0.0005")]
DEFAULT_RGBA = {
    "mug": (0.9, 0.9, 0.9, 1.0),
    "cup": (0.85, 0.1, 0.1, 1.0),
    "bowl": (0.95, 0.95, 0.95, 1.0),
    "plate": (0.95, 0.95, 0.95, 1.0),
    "apple": (0.85, 0.1, 0.1, 1.0),
    "banana": (0.95, 0.85, 0.1, 1.0),
    "tape": (0.5, 0.5, 0.5, 1.0),
    "spoon": (0.6, 0.6, 0.62, 1.0),
}


def instance_symbol(instance: str) -> str:
    """``cup_2`` -> ``cup``; ``button_red`` -> ``button``; ``fridge`` -> ``fridge``."""
    head, _, tail = instance.rpartition("_")
    if head and (tail.isdigit() or tail in ("red", "green", "blue")):
        return head
    return instance


def device_of(instance: str) -> str:
    """What a mask of ``instance`` acts on: a device's start button is the device (microwave_start ->
    microwave), as the Arena resolves it; anything else is itself."""
    return instance.removesuffix("_start")


def instance_names(pool: dict[str, int]) -> list[str]:
    """Instance ids of a pool ``{symbol: count}``: ``cup``, ``cup_2``, ..."""
    out = []
    for symbol, count in pool.items():
        out += [symbol if i == 0 else f"{symbol}_{i + 1}" for i in range(int(count))]
    return out


class ProceduralObject(MujocoXMLObject):
    def __init__(self, name: str, xml: str):
        super().__init__(write_xml(name, xml), name=name, joints=_FREE, obj_type="all", duplicate_collision_geoms=True)


def _ring(x: Mjcf, r: float, h: float, t: float, z: float, rgba, n: int = 10, tag: str = "wall") -> list[str]:
    """A cylindrical wall of ``n`` boxes, outer radius ``r``, height ``h`` centred at height ``z``."""
    half_w = r * math.tan(math.pi / n) + 0.001
    out = []
    for i in range(n):
        a = 2 * math.pi * i / n
        rc = r - t / 2
        out.append(
            x.box(
                (rc * math.cos(a), rc * math.sin(a), z),
                (t / 2, half_w, h / 2),
                rgba,
                f"{tag}{i}",
                extra=f'euler="0 0 {a:.4f}" density="400"',
            )
        )
    return out


def _procedural(symbol: str, name: str, dims: dict[str, Any], scale: float) -> ProceduralObject:
    rgba = DEFAULT_RGBA[symbol]
    x = Mjcf(name)
    d = {k: v * scale for k, v in dims.items() if k != "scale_step"}
    bottom = None  # the body frame's height above the object's lowest point: half the height unless set
    if symbol in ("mug", "bowl", "plate"):  # a plate: a shallow bowl, whose low rim a gripper pinches
        r, h, t = d["r"], d["h"], d["t"]
        # a plate is plastic (0.09 kg): held at its rim, one of 0.16 kg (a 2 cm rim) tipped out of the pads (seed 50)
        floor = 'density="400"' if symbol == "plate" else ""
        parts = _ring(x, r, h, t, 0.0, rgba) + [x.cyl((0, 0, -h / 2 + t / 2), r - t, t / 2, rgba, "base", floor)]
        if symbol == "mug":
            parts.append(x.box((r + 0.012, 0, 0), (0.012, 0.006, h / 3), rgba, "handle"))
        half = (r, r, h / 2)
    elif symbol == "cup":
        r, h, t = d["r"], d["h"], d["t"]
        # upside down: closed top, open bottom, so it covers what it is put over; its foot is on top
        # (a gripper that opens 8 cm can take the foot, not the 10 cm cup)
        fr, fh = d.get("foot_r", 0.0), d.get("foot_h", 0.0)
        plastic = 'density="400"'  # as the wall: cup_2 (0.2 kg, not 0.31) stays in a friction grip of its foot
        parts = _ring(x, r, h, t, 0.0, rgba) + [x.cyl((0, 0, h / 2 - t / 2), r - t / 2, t / 2, rgba, "top", plastic)]
        if fr > 0 and fh > 0:
            parts.append(x.cyl((0, 0, h / 2 + fh / 2), fr, fh / 2, rgba, "foot", plastic))
        half, bottom = (r, r, (h + fh) / 2), -h / 2
    elif symbol == "apple":
        r = d["r"]
        parts = [
            x.geom("sphere", (0, 0, 0), (r,), rgba, "flesh", extra='density="600" condim="6" friction="1 0.05 0.02"'),
            x.cyl((0, 0, r + 0.006), 0.003, 0.008, (0.3, 0.2, 0.1, 1), "stem"),
        ]
        half = (r, r, r + 0.007)
    elif symbol == "banana":
        r, h = d["r"], d["h"]
        parts = [
            x.geom("capsule", (0, -h / 4, 0), (r, h / 4), rgba, "a", extra='euler="1.5708 0 0.35" density="600"'),
            x.geom("capsule", (0, h / 4, 0), (r, h / 4), rgba, "b", extra='euler="1.5708 0 -0.35" density="600"'),
        ]
        half = (r + 0.03, h / 2 + r, r)
    elif symbol == "tape":
        r, h = d["r"], d["h"]
        parts = _ring(x, r, h, 0.012, 0.0, rgba, n=8)
        half = (r, r, h / 2)
    elif symbol == "spoon":
        r, h = d["r"], d["h"]
        parts = [
            x.geom("capsule", (0, -h / 6, 0), (r * 0.5, h / 3), rgba, "stick", extra='euler="1.5708 0 0"'),
            x.geom("ellipsoid", (0, h / 3, 0), (r * 2, r * 3, r), rgba, "bowl"),
        ]
        half = (2 * r, h / 2 + r, r)
    else:
        raise KeyError(f"no procedural builder for {symbol!r}")
    xml = x.document("".join(parts), half, -half[2] if bottom is None else bottom)
    return ProceduralObject(name, xml)


def build_movable(instance: str, dims: dict[str, dict[str, Any]]) -> MujocoXMLObject:
    """The object for instance id ``instance`` (``cup_2`` is built ``scale_step`` larger than ``cup``)."""
    symbol = instance_symbol(instance)
    index = int(instance.rpartition("_")[2]) - 1 if instance != symbol else 0
    if symbol in ROBOSUITE_OBJECTS:
        return ROBOSUITE_OBJECTS[symbol](name=instance)
    if symbol not in dims:
        raise KeyError(f"unknown movable {symbol!r}")
    scale = 1.0 + dims[symbol].get("scale_step", 0.0) * index
    return _procedural(symbol, instance, dims[symbol], scale)
