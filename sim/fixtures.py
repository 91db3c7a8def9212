"""Procedural MJCF fixtures of the kitchen: the things that are never picked up.

Every fixture is a :class:`Fixture`, a robosuite ``MujocoXMLObject`` built from generated MJCF
(boxes and cylinders, no meshes, so the model compiles fast). Its frame sits on the floor at
the centre of its footprint with the front facing local +x. Articulations are the ones the
ontology needs: hinged doors (``door_hinge``), a drawer slide (``drawer_slide``), push buttons
(``*_press``) and the fuse box lever (``lever_hinge``). Skills target named sites, never raw ids:

- ``handle``: where the gripper takes a door or drawer,
- ``inside``: a box site spanning the free volume of a container (its size is the half-extent),
- ``surface``: a box site spanning the free volume above an open surface,
- ``press``: where a button or switch is pushed (one per toggleable part).

Geometry sizes come from ``conf/scene/default.yaml`` (``fixtures:``); only the layout of the
pieces relative to those sizes lives here.
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from robosuite.models.objects import MujocoXMLObject

from sim.scene import LAMP_BASE

_XML_DIR = Path(tempfile.mkdtemp(prefix="beast_mjcf_"))

# Colours of accents that are not part of the scene's colour attributes.
METAL = (0.6, 0.6, 0.62, 1.0)
DARK = (0.12, 0.12, 0.12, 1.0)
GLASS = (0.2, 0.25, 0.3, 1.0)


def _f(values: Any) -> str:
    return " ".join(f"{float(v):.4g}" for v in values)


@dataclass
class JointSpec:
    """An articulation of a fixture: local joint name, its closed and open (or pressed) values."""

    name: str
    closed: float
    open: float


@dataclass
class Mjcf:
    """A small MJCF writer: geoms, child bodies, sites and materials of one fixture or object."""

    name: str
    geoms: list[str] = field(default_factory=list)
    materials: list[str] = field(default_factory=list)
    _n: int = 0

    def _gname(self, name: str | None) -> str:
        self._n += 1
        return name or f"g{self._n}"

    def box(self, pos, half, rgba, name: str | None = None, extra: str = "") -> str:
        return (
            f'<geom name="{self._gname(name)}" type="box" pos="{_f(pos)}" size="{_f(half)}" '
            f'rgba="{_f(rgba)}" group="0" {extra}/>'
        )

    def cyl(self, pos, radius, half_h, rgba, name: str | None = None, extra: str = "") -> str:
        return (
            f'<geom name="{self._gname(name)}" type="cylinder" pos="{_f(pos)}" size="{radius:.4g} {half_h:.4g}" '
            f'rgba="{_f(rgba)}" group="0" {extra}/>'
        )

    def geom(self, kind: str, pos, size, rgba, name: str | None = None, extra: str = "") -> str:
        return (
            f'<geom name="{self._gname(name)}" type="{kind}" pos="{_f(pos)}" size="{_f(size)}" '
            f'rgba="{_f(rgba)}" group="0" {extra}/>'
        )

    @staticmethod
    def site(name: str, pos, half=(0.01, 0.01, 0.01), kind: str = "box") -> str:
        return f'<site name="{name}" type="{kind}" pos="{_f(pos)}" size="{_f(half)}" rgba="0 0 0 0" group="3"/>'

    def document(self, body: str, half_extent: tuple[float, float, float], bottom: float, joint: str = "") -> str:
        """A MujocoXMLObject-shaped file: ``worldbody/body/body[name=object]`` plus the three sites."""
        hx, hy, hz = half_extent
        return (
            f'<mujoco model="{self.name}"><asset>{"".join(self.materials)}</asset><worldbody><body>'
            f'<body name="object">{joint}{body}</body>'
            f'<site rgba="0 0 0 0" size="0.005" pos="0 0 {bottom:.4g}" name="bottom_site"/>'
            f'<site rgba="0 0 0 0" size="0.005" pos="0 0 {bottom + 2 * hz:.4g}" name="top_site"/>'
            f'<site rgba="0 0 0 0" size="0.005" pos="{max(hx, hy):.4g} {max(hx, hy):.4g} 0" '
            f'name="horizontal_radius_site"/>'
            f"</body></worldbody></mujoco>"
        )


def write_xml(name: str, text: str) -> str:
    path = _XML_DIR / f"{name}.xml"
    path.write_text(text)
    return str(path)


class Fixture(MujocoXMLObject):
    """A fixed, possibly articulated fixture with named sites and joints.

    ``symbol`` is the ontology name (``fridge``); ``joints`` maps each local joint name to its
    closed/open values; ``parts`` maps part instance ids (``button_red``, ``lever``) to the local
    body name that carries them; ``body_geoms`` are the geoms recoloured by the colour attribute.
    """

    def __init__(
        self,
        symbol: str,
        xml: str,
        size: tuple[float, float, float],
        joints: dict[str, JointSpec] | None = None,
        parts: dict[str, str] | None = None,
        sites: tuple[str, ...] = (),
        body_geoms: tuple[str, ...] = ("body",),
    ):
        self.symbol = symbol
        self.size = size
        self.joint_specs_local = joints or {}
        self.parts = parts or {}
        self.site_names = sites
        self.body_geom_names = body_geoms
        super().__init__(
            write_xml(symbol, xml), name=symbol, joints=None, obj_type="all", duplicate_collision_geoms=True
        )

    def name_of(self, local: str) -> str:
        """The model name of a local element (robosuite prefixes every name with ``<symbol>_``)."""
        return f"{self.naming_prefix}{local}"


# -- builders ------------------------------------------------------------------------------
def _hollow_box(x: Mjcf, w: float, d: float, h: float, z0: float, t: float, rgba, tag: str = "body") -> list[str]:
    """Five walls of a box open at the front (+x): bottom, top, back, left, right."""
    hw, hd, hh = w / 2, d / 2, h / 2
    zc = z0 + hh
    return [
        x.box((0, 0, z0 + t / 2), (hd, hw, t / 2), rgba, f"{tag}_bottom"),
        x.box((0, 0, z0 + h - t / 2), (hd, hw, t / 2), rgba, f"{tag}_top"),
        x.box((-hd + t / 2, 0, zc), (t / 2, hw, hh), rgba, f"{tag}_back"),
        x.box((0, -hw + t / 2, zc), (hd, t / 2, hh), rgba, f"{tag}_left"),
        x.box((0, hw - t / 2, zc), (hd, t / 2, hh), rgba, f"{tag}_right"),
    ]


def _door(x: Mjcf, w: float, d: float, h: float, z0: float, t: float, rgba, damping: float) -> str:
    """A door hinged on the left front edge; negative angles swing it outwards."""
    return (
        f'<body name="door" pos="{_f((d / 2 + t / 2, -w / 2, z0 + h / 2))}">'
        f'<joint name="door_hinge" type="hinge" axis="0 0 1" range="-1.9 0" damping="{damping}" '
        f'frictionloss="1" limited="true"/>'
        + x.box((0, w / 2, 0), (t / 2, w / 2, h / 2), rgba, "door")
        + x.box((t / 2 + 0.02, w - 0.06, 0), (0.01, 0.012, min(0.08, h / 4)), METAL, "door_handle")
        + Mjcf.site("handle", (t / 2 + 0.03, w - 0.06, 0))
        + "</body>"
    )


def _button(x: Mjcf, name: str, pos, radius: float, rgba, travel: float) -> str:
    """A push button on a front panel: a slide joint along -x."""
    return (
        f'<body name="{name}" pos="{_f(pos)}">'
        f'<joint name="{name}_press" type="slide" axis="-1 0 0" range="0 {travel}" damping="5" '
        f'stiffness="200" limited="true"/>'
        + x.cyl((0, 0, 0), radius, 0.01, rgba, f"{name}_cap", extra='euler="0 1.5708 0"')
        + Mjcf.site(f"{name}_site", (0.012, 0, 0))
        + "</body>"
    )


def build_fixture(symbol: str, dims: dict[str, Any], rgba: tuple[float, ...]) -> Fixture:
    """The fixture ``symbol`` with sizes ``dims`` (one entry of conf ``fixtures:``) and body colour ``rgba``."""
    builder = _BUILDERS.get(symbol)
    if builder is None:
        raise KeyError(f"no builder for fixture {symbol!r}; known: {sorted(_BUILDERS)}")
    return builder(symbol, dims, tuple(rgba))


def _container(symbol: str, dims: dict, rgba, *, base_h: float, door: bool, buttons: dict[str, Any] | None = None):
    """A box on a stand with a hinged door (cabinet, fridge, microwave, time machine)."""
    w, d, h, t = dims["width"], dims["depth"], dims["height"], dims["wall"]
    x = Mjcf(symbol)
    parts = []
    if base_h > 0:
        parts.append(x.box((0, 0, base_h / 2), (d / 2, w / 2, base_h / 2), rgba, "body_stand"))
    parts += _hollow_box(x, w, d, h, base_h, t, rgba)
    if door:
        parts.append(_door(x, w, d, h, base_h, t, rgba, dims.get("door_damping", 2.0)))
    joints = {"door_hinge": JointSpec("door_hinge", 0.0, -dims.get("open_angle", 1.6))} if door else {}
    inside_half = (d / 2 - t * 1.5, w / 2 - t * 1.5, h / 2 - t * 1.5)
    parts.append(Mjcf.site("inside", (0, 0, base_h + h / 2), inside_half))
    pnames: dict[str, str] = {}
    for bname, (bpos, brgba) in (buttons or {}).items():
        parts.append(_button(x, bname, bpos, dims.get("button_radius", 0.025), brgba, dims.get("button_travel", 0.01)))
        joints[f"{bname}_press"] = JointSpec(f"{bname}_press", 0.0, dims.get("button_travel", 0.01))
        pnames[bname] = bname
    total_h = base_h + h
    xml = x.document("".join(parts), (d / 2, w / 2, total_h / 2), 0.0)
    body_geoms = tuple(n for n in ("body_stand", "body_bottom", "body_top", "body_back", "body_left", "body_right"))
    return Fixture(symbol, xml, (w, d, total_h), joints, pnames, ("inside", "handle"), body_geoms + ("door",))


def _door_box(symbol: str, dims: dict, rgba) -> Fixture:
    """Cabinet and fridge: a box with one hinged door on a stand (raised into the arm's reach)."""
    return _container(symbol, dims, rgba, base_h=dims["base_height"], door=True)


def _device_with_panel(symbol: str, dims: dict, rgba) -> Fixture:
    """Microwave / time machine with a side panel that carries the start button and a display."""
    w, d, h, base, t = dims["width"], dims["depth"], dims["height"], dims["base_height"], dims["wall"]
    panel = dims["panel"]
    x = Mjcf(symbol)
    parts = [x.box((0, 0, base / 2), (d / 2, (w + panel) / 2, base / 2), rgba, "body_stand")]
    # The cavity is offset to -y; the control panel fills the +y strip.
    cav = _hollow_box(x, w, d, h, base, t, rgba)
    parts.append(f'<body name="cavity" pos="0 {-panel / 2:.4g} 0">' + "".join(cav))
    parts.append(_door(x, w, d, h, base, t, GLASS if symbol == "microwave" else rgba, dims.get("door_damping", 2.0)))
    parts.append(Mjcf.site("inside", (0, 0, base + h / 2), (d / 2 - 1.5 * t, w / 2 - 1.5 * t, h / 2 - 1.5 * t)))
    parts.append("</body>")
    parts.append(x.box((0, w / 2, base + h / 2), (d / 2, panel / 2, h / 2), rgba, "body_panel"))
    parts.append(x.box((d / 2 + 0.002, w / 2, base + h * 0.85), (0.003, panel / 3, 0.025), DARK, "display"))
    parts.append(
        _button(x, "start", (d / 2 + 0.01, w / 2, base + h * 0.45), dims["button_radius"], (0.1, 0.7, 0.1, 1), 0.01)
    )
    joints = {
        "door_hinge": JointSpec("door_hinge", 0.0, -dims["open_angle"]),
        "start_press": JointSpec("start_press", 0.0, dims["button_travel"]),
    }
    xml = x.document("".join(parts), (d / 2, (w + panel) / 2, (base + h) / 2), 0.0)
    geoms = ("body_stand", "body_bottom", "body_top", "body_back", "body_left", "body_right", "body_panel")
    return Fixture(symbol, xml, (w + panel, d, base + h), joints, {"start": "start"}, ("inside", "handle"), geoms)


def _drawer(symbol: str, dims: dict, rgba) -> Fixture:
    """A chest with one drawer on a slide joint; the drawer's ``inside`` site moves with it."""
    w, d, h, t = dims["width"], dims["depth"], dims["height"], dims["wall"]
    dh = dims["drawer_height"]
    x = Mjcf(symbol)
    z_drawer = h - dh - t
    parts = [
        x.box((0, 0, z_drawer / 2), (d / 2, w / 2, z_drawer / 2), rgba, "body_base"),
        x.box((0, 0, h - t / 2), (d / 2, w / 2, t / 2), rgba, "body_top"),
        x.box((-d / 2 + t / 2, 0, z_drawer + (dh + t) / 2), (t / 2, w / 2, (dh + t) / 2), rgba, "body_back"),
        x.box((0, -w / 2 + t / 2, z_drawer + (dh + t) / 2), (d / 2, t / 2, (dh + t) / 2), rgba, "body_left"),
        x.box((0, w / 2 - t / 2, z_drawer + (dh + t) / 2), (d / 2, t / 2, (dh + t) / 2), rgba, "body_right"),
    ]
    iw, idp = w - 2 * t - 0.01, d - 2 * t
    gap = 0.003  # the tray rides on its slide clear of the chest (it sat in its top and side boards: stuck)
    tray = [
        f'<body name="tray" pos="{t / 2:.4g} 0 {z_drawer + gap:.4g}">',
        f'<joint name="tray_slide" type="slide" axis="1 0 0" range="0 {dims["travel"]}" damping="10" '
        f'frictionloss="2" limited="true"/>',
        x.box((0, 0, t / 2), (idp / 2, iw / 2, t / 2), rgba, "tray_bottom"),
        x.box((idp / 2 - t / 2, 0, dh / 2 - gap), (t / 2, w / 2 - t - gap, dh / 2 - gap), rgba, "tray_front"),
        x.box((-idp / 2 + t / 2, 0, dh / 2 - gap), (t / 2, iw / 2, dh / 2 - gap), rgba, "tray_back"),
        x.box((0, -iw / 2 + t / 2, dh / 2 - gap), (idp / 2, t / 2, dh / 2 - gap), rgba, "tray_left"),
        x.box((0, iw / 2 - t / 2, dh / 2 - gap), (idp / 2, t / 2, dh / 2 - gap), rgba, "tray_right"),
        # a knob on a stem, pointing out of the front (its long axis is horizontal: the explorer reads
        # a drawer from it): the fingers close across its head sideways, so the hand (0.2 m along its
        # closing line) lies level under the top board; a horizontal pull bar, closed on vertically,
        # stood the hand upright and it met the board 9 cm above the bar first
        x.cyl((idp / 2 + 0.014, 0, dh / 2), 0.008, 0.014, METAL, "pull_handle_stem", extra='euler="0 1.5708 0"'),
        x.cyl((idp / 2 + 0.04, 0, dh / 2), 0.018, 0.012, METAL, "pull_handle", extra='euler="0 1.5708 0"'),
        Mjcf.site("handle", (idp / 2 + 0.045, 0, dh / 2)),  # the fingers close over most of the head
        Mjcf.site("inside", (0, 0, t + (dh - t) / 2), (idp / 2 - 1.5 * t, iw / 2 - 1.5 * t, (dh - t) / 2)),
        "</body>",
    ]
    xml = x.document("".join(parts + tray), (d / 2, w / 2, h / 2), 0.0)
    joints = {"tray_slide": JointSpec("tray_slide", 0.0, dims["travel"])}
    geoms = ("body_base", "body_top", "body_back", "body_left", "body_right", "tray_front")
    return Fixture(symbol, xml, (w, d, h), joints, {}, ("inside", "handle"), geoms)


def _fuse_box(symbol: str, dims: dict, rgba) -> Fixture:
    """A wall box on a post with a door; inside, the lever (hinge about y: up is power on)."""
    w, d, h, t, post = dims["width"], dims["depth"], dims["height"], dims["wall"], dims["post_height"]
    x = Mjcf(symbol)
    parts = [x.box((-d / 4, 0, post / 2), (d / 4, w / 4, post / 2), METAL, "post")]
    parts += _hollow_box(x, w, d, h, post, t, rgba)
    parts.append(_door(x, w, d, h, post, t, rgba, dims.get("door_damping", 1.0)))
    lever_len = dims["lever_length"]
    parts.append(
        f'<body name="lever" pos="{-d / 2 + 2 * t:.4g} 0 {post + h / 2:.4g}">'
        f'<joint name="lever_hinge" type="hinge" axis="0 -1 0" range="-0.2 1.4" damping="2" limited="true"/>'
        + x.box((0.01, 0, 0), (0.012, 0.04, 0.02), DARK, "lever_base")
        + x.geom(
            "capsule",
            (lever_len / 2, 0, 0),
            (0.012, lever_len / 2),
            (0.85, 0.1, 0.1, 1),
            "lever_arm",
            extra='euler="0 1.5708 0"',
        )
        + Mjcf.site("lever_site", (lever_len, 0, 0))
        + "</body>"
    )
    parts.append(Mjcf.site("inside", (0, 0, post + h / 2), (d / 2 - 1.5 * t, w / 2 - 1.5 * t, h / 2 - 1.5 * t)))
    joints = {
        "door_hinge": JointSpec("door_hinge", 0.0, -dims["open_angle"]),
        "lever_hinge": JointSpec("lever_hinge", dims["lever_off"], dims["lever_on"]),
    }
    xml = x.document("".join(parts), (d / 2, w / 2, (post + h) / 2), 0.0)
    geoms = ("body_bottom", "body_top", "body_back", "body_left", "body_right", "door")
    return Fixture(symbol, xml, (w, d, post + h), joints, {"lever": "lever"}, ("inside", "handle"), geoms)


def _color_changer(symbol: str, dims: dict, rgba) -> Fixture:
    """A stand with a round plate (the ``surface``) and a panel of red, green and blue buttons."""
    w, d, h = dims["width"], dims["depth"], dims["height"]
    x = Mjcf(symbol)
    pr = dims["plate_radius"]
    parts = [
        x.box((0, 0, h / 2), (d / 2, w / 2, h / 2), rgba, "body"),
        x.cyl((0, -w / 6, h + 0.01), pr, 0.01, METAL, "plate"),
        Mjcf.site(
            "surface",
            (0, -w / 6, h + 0.02 + dims["surface_height"] / 2),
            (pr * 0.7, pr * 0.7, dims["surface_height"] / 2),
        ),
        x.box((d / 2 - 0.05, w / 3, h + 0.08), (0.04, w / 6, 0.08), DARK, "panel"),
    ]
    joints: dict[str, JointSpec] = {}
    parts_map = {}
    colours = {"red": (0.9, 0.1, 0.1, 1), "green": (0.1, 0.8, 0.1, 1), "blue": (0.1, 0.2, 0.9, 1)}
    for i, (cname, crgba) in enumerate(colours.items()):
        bname = f"button_{cname}"
        y = w / 3 + (i - 1) * (w / 9)
        parts.append(
            _button(x, bname, (d / 2 - 0.005, y, h + 0.1), dims["button_radius"], crgba, dims["button_travel"])
        )
        joints[f"{bname}_press"] = JointSpec(f"{bname}_press", 0.0, dims["button_travel"])
        parts_map[bname] = bname
    xml = x.document("".join(parts), (d / 2, w / 2, (h + 0.2) / 2), 0.0)
    return Fixture(symbol, xml, (w, d, h + 0.2), joints, parts_map, ("surface",), ("body",))


def _sink(symbol: str, dims: dict, rgba) -> Fixture:
    """A counter block with a basin (the ``surface``), a tap with a lever (its ``press`` switch) and a water
    column shown when running."""
    w, d, h, t = dims["width"], dims["depth"], dims["height"], dims["wall"]
    bw, bd, bh = dims["basin_width"], dims["basin_depth"], dims["basin_height"]
    x = Mjcf(symbol)
    zb = h - bh
    side = (w - bw) / 2
    front = (d - bd) / 2
    parts = [
        x.box((0, 0, zb / 2), (d / 2, w / 2, zb / 2), rgba, "body"),
        x.box((0, -(bw / 2 + side / 2), zb + bh / 2), (d / 2, side / 2, bh / 2), rgba, "body_l"),
        x.box((0, bw / 2 + side / 2, zb + bh / 2), (d / 2, side / 2, bh / 2), rgba, "body_r"),
        x.box((bd / 2 + front / 2, 0, zb + bh / 2), (front / 2, bw / 2, bh / 2), rgba, "body_f"),
        x.box((-(bd / 2 + front / 2), 0, zb + bh / 2), (front / 2, bw / 2, bh / 2), rgba, "body_b"),
        x.box((0, 0, zb + t / 2), (bd / 2, bw / 2, t / 2), METAL, "basin"),
        x.geom("capsule", (-d / 2 + 0.06, 0, h + 0.12), (0.015, 0.12), METAL, "tap_post"),
        x.geom("capsule", (-d / 2 + 0.14, 0, h + 0.24), (0.012, 0.08), METAL, "tap_spout", extra='euler="0 1.5708 0"'),
        # the tap's lever stands on the spout, in front of the post: the switch a fingertip pushes (the
        # post's top, 0.54 m behind the sink's front, is out of the arm's reach from a real base pose)
        x.geom("capsule", (-d / 2 + 0.17, 0, h + 0.285), (0.008, 0.03), METAL, "tap_lever"),
        x.cyl(
            (-d / 2 + 0.21, 0, h + 0.1), 0.012, 0.13, (0.3, 0.5, 1.0, 0.0), "water", extra='contype="0" conaffinity="0"'
        ),
        Mjcf.site("surface", (0, 0, zb + t + (bh + 0.1) / 2), (bd / 2 - 0.03, bw / 2 - 0.03, (bh + 0.1) / 2)),
        Mjcf.site("press", (-d / 2 + 0.17, 0, h + 0.285)),
    ]
    xml = x.document("".join(parts), (d / 2, w / 2, (h + 0.3) / 2), 0.0)
    return Fixture(symbol, xml, (w, d, h), {}, {}, ("surface",), ("body", "body_l", "body_r", "body_f", "body_b"))


def _trash_can(symbol: str, dims: dict, rgba) -> Fixture:
    w, h, t = dims["width"], dims["height"], dims["wall"]
    x = Mjcf(symbol)
    hw = w / 2
    parts = [
        x.box((0, 0, t / 2), (hw, hw, t / 2), rgba, "body_bottom"),
        x.box((hw - t / 2, 0, h / 2), (t / 2, hw, h / 2), rgba, "body_f"),
        x.box((-hw + t / 2, 0, h / 2), (t / 2, hw, h / 2), rgba, "body_b"),
        x.box((0, hw - t / 2, h / 2), (hw, t / 2, h / 2), rgba, "body_r"),
        x.box((0, -hw + t / 2, h / 2), (hw, t / 2, h / 2), rgba, "body_l"),
        Mjcf.site("surface", (0, 0, h / 2 + t), (hw - 2 * t, hw - 2 * t, h / 2 - t)),
    ]
    xml = x.document("".join(parts), (hw, hw, h / 2), 0.0)
    return Fixture(
        symbol, xml, (w, w, h), {}, {}, ("surface",), ("body_bottom", "body_f", "body_b", "body_r", "body_l")
    )


def _lamp(symbol: str, dims: dict, rgba) -> Fixture:
    """A floor lamp; its bulb material's emission and colour show on/off in RGB, and it has a light."""
    h, r = dims["height"], dims["bulb_radius"]
    x = Mjcf(symbol)
    x.materials.append('<material name="bulb" rgba="0.35 0.35 0.3 1" emission="0" specular="0.2"/>')
    parts = [
        x.cyl((0, 0, 0.02), LAMP_BASE / 2, 0.02, rgba, "body"),
        x.cyl((0, 0, h / 2), 0.015, h / 2, METAL, "pole"),
        f'<geom name="bulb" type="sphere" pos="0 0 {h + r:.4g}" size="{r:.4g}" material="bulb" group="0"/>',
        f'<light name="light" pos="0 0 {h + r:.4g}" dir="0 0 -1" diffuse="0.9 0.85 0.7" active="false" '
        f'castshadow="false" attenuation="1 0.2 0"/>',
        Mjcf.site("press", (0, 0, h * 0.6)),
    ]
    xml = x.document("".join(parts), (LAMP_BASE / 2, LAMP_BASE / 2, (h + 2 * r) / 2), 0.0)
    return Fixture(symbol, xml, (LAMP_BASE, LAMP_BASE, h + 2 * r), {}, {}, (), ("body",))


def _shelf(symbol: str, dims: dict, rgba) -> Fixture:
    w, d, h, t = dims["width"], dims["depth"], dims["height"], dims["wall"]
    x = Mjcf(symbol)
    zs = dims["shelf_height"]
    parts = [
        x.box((0, -w / 2 + t / 2, h / 2), (d / 2, t / 2, h / 2), rgba, "body_l"),
        x.box((0, w / 2 - t / 2, h / 2), (d / 2, t / 2, h / 2), rgba, "body_r"),
        x.box((-d / 2 + t / 2, 0, h / 2), (t / 2, w / 2, h / 2), rgba, "body_back"),
        x.box((0, 0, t / 2), (d / 2, w / 2 - t, t / 2), rgba, "body_low"),
        x.box((0, 0, zs - t / 2), (d / 2, w / 2 - t, t / 2), rgba, "body_mid"),
        x.box((0, 0, h - t / 2), (d / 2, w / 2 - t, t / 2), rgba, "body_top"),
        Mjcf.site(
            "surface",
            (t / 2, 0, zs + dims["surface_height"] / 2),
            (d / 2 - t - 0.02, w / 2 - 2 * t, dims["surface_height"] / 2),
        ),
    ]
    xml = x.document("".join(parts), (d / 2, w / 2, h / 2), 0.0)
    return Fixture(
        symbol,
        xml,
        (w, d, h),
        {},
        {},
        ("surface",),
        ("body_l", "body_r", "body_back", "body_low", "body_mid", "body_top"),
    )


def _table(symbol: str, dims: dict, rgba) -> Fixture:
    w, d, h, t = dims["width"], dims["depth"], dims["height"], dims["wall"]
    x = Mjcf(symbol)
    parts = [x.box((0, 0, h - t / 2), (d / 2, w / 2, t / 2), rgba, "body")]
    for i, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
        parts.append(
            x.box((sx * (d / 2 - 0.04), sy * (w / 2 - 0.04), (h - t) / 2), (0.02, 0.02, (h - t) / 2), rgba, f"leg{i}")
        )
    parts.append(
        Mjcf.site(
            "surface", (0, 0, h + dims["surface_height"] / 2), (d / 2 - 0.05, w / 2 - 0.05, dims["surface_height"] / 2)
        )
    )
    xml = x.document("".join(parts), (d / 2, w / 2, h / 2), 0.0)
    return Fixture(symbol, xml, (w, d, h), {}, {}, ("surface",), ("body",))


def _counter(symbol: str, dims: dict, rgba) -> Fixture:
    w, d, h = dims["width"], dims["depth"], dims["height"]
    x = Mjcf(symbol)
    parts = [
        x.box((0, 0, h / 2), (d / 2, w / 2, h / 2), rgba, "body"),
        Mjcf.site(
            "surface", (0, 0, h + dims["surface_height"] / 2), (d / 2 - 0.05, w / 2 - 0.05, dims["surface_height"] / 2)
        ),
    ]
    xml = x.document("".join(parts), (d / 2, w / 2, h / 2), 0.0)
    return Fixture(symbol, xml, (w, d, h), {}, {}, ("surface",), ("body",))


_BUILDERS = {
    "table": _table,
    "counter": _counter,
    "shelf": _shelf,
    "cabinet": _door_box,
    "drawer": _drawer,
    "microwave": _device_with_panel,
    "fridge": _door_box,
    "sink": _sink,
    "time_machine": _device_with_panel,
    "color_changer": _color_changer,
    "fuse_box": _fuse_box,
    "trash_can": _trash_can,
    "lamp": _lamp,
}

#: Fixtures whose placement region is the ``inside`` site (closed containers); the rest use ``surface``.
CONTAINERS = ("cabinet", "drawer", "microwave", "fridge", "time_machine")


def yaw_facing(x: float, y: float) -> float:
    """The yaw that turns a fixture's front (+x) towards the room centre from (x, y)."""
    return math.atan2(-y, -x)
