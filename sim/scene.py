"""Scene specs and the seeded scene sampler.

A :class:`SceneSpec` says which fixture stands where (slot or pose), in which colour and
whether it starts open; which movable instances are present, where each starts (``on`` a
receptacle: on a surface or inside a container, or ``under`` a cup), their colours and
statuses (broken, dirty, filled); and whether the mains power is on (the fuse box lever).
It saves to and loads from YAML or JSON, so a scene can be written by hand::

    powered: false
    fixtures: {fridge: {slot: 3, open: false}, table: {pose: [0.0, 1.8, -1.5708]}}  # others: default slots
    objects:
      - {id: milk, on: fridge}
      - {id: apple, on: table, colour: green}
      - {id: cup, on: table}
      - {id: lemon, under: cup}

:func:`sample_scene` draws one from a seed and ``conf/scene/default.yaml``. Problems are
:class:`SceneError` (a ``ValueError``) with a one-line message; checks that need geometry
(does it fit, do placements overlap) run when :class:`sim.world.World` applies the spec.
"""

from __future__ import annotations

import copy
import functools
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from sim.ontology import default_ontology

DEFAULT_CONFIG = Path(__file__).resolve().parent.parent / "conf" / "scene" / "default.yaml"


class SceneError(ValueError):
    """An invalid scene spec; the message is one line naming the entry and the problem."""


@functools.lru_cache(maxsize=4)
def _load(path: str) -> dict[str, Any]:
    return yaml.safe_load(Path(path).read_text())


def load_scene_config(path: str | Path | None = None) -> dict[str, Any]:
    """The parsed scene config (a fresh copy: callers may modify it)."""
    return copy.deepcopy(_load(str(path or DEFAULT_CONFIG)))


def override_config(cfg: dict[str, Any], overrides: list[str]) -> dict[str, Any]:
    """``cfg`` with ``key.sub=value`` overrides (values parsed as YAML); a key the config lacks is an error."""
    import yaml

    for o in overrides:
        key, sep, value = o.partition("=")
        parts = key.split(".")
        node = cfg
        for k in parts[:-1]:
            node = node.get(k) if isinstance(node, dict) else None
            if not isinstance(node, dict):
                break
        if not sep or not isinstance(node, dict) or parts[-1] not in node:
            raise SceneError(
                f"override {o!r}: no such key in the scene config (conf/scene/default.yaml); use key.sub=value"
            )
        node[parts[-1]] = yaml.safe_load(value)
    return cfg


@dataclass
class FixtureSpec:
    slot: int | None = None  # index into conf ``slots``
    pose: list[float] | None = None  # [x, y, yaw]; wins over slot
    colour: str | None = None
    open: bool = False


@dataclass
class ObjectSpec:
    id: str  # instance id: symbol, or symbol_2, symbol_3 for more of the same
    on: str | None = None  # receptacle (fixture, or a bowl/plate instance)
    under: str | None = None  # cup instance that covers it
    colour: str | None = None
    xy: list[float] | None = None  # optional position in the receptacle's region, each in [-1, 1]
    broken: bool = False
    dirty: bool = False
    filled: bool = False


@dataclass
class SceneSpec:
    fixtures: dict[str, FixtureSpec] = field(default_factory=dict)
    objects: list[ObjectSpec] = field(default_factory=list)
    powered: bool = True
    seed: int | None = None

    # -- io --------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["fixtures"] = {k: {a: b for a, b in v.items() if b is not None} for k, v in d["fixtures"].items()}
        d["objects"] = [{a: b for a, b in o.items() if b is not None and b is not False} for o in d["objects"]]
        return d

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> SceneSpec:
        if not isinstance(data, dict):
            raise SceneError(f"a scene spec must be a mapping, got {type(data).__name__}")
        unknown = set(data) - {"fixtures", "objects", "powered", "seed"}
        if unknown:
            raise SceneError(f"unknown scene keys {sorted(unknown)}; use fixtures, objects, powered, seed")
        fixtures = {}
        for name, f in (data.get("fixtures") or {}).items():
            try:
                fixtures[name] = FixtureSpec(**(f or {}))
            except TypeError as e:
                raise SceneError(f"fixtures.{name}: {e}") from None
        objects = []
        for i, o in enumerate(data.get("objects") or []):
            if isinstance(o, str):
                o = {"id": o}
            if isinstance(o, dict):  # YAML 1.1 reads a bare ``on:`` key as the boolean True
                o = {("on" if k is True else k): v for k, v in o.items()}
            try:
                objects.append(ObjectSpec(**o))
            except TypeError as e:
                raise SceneError(f"objects[{i}]: {e}") from None
        spec = cls(fixtures, objects, bool(data.get("powered", True)), data.get("seed"))
        spec.validate()
        return spec

    def save(self, path: str | Path) -> Path:
        from sim.files import atomic_write_text

        path = Path(path)
        d = self.to_dict()
        text = json.dumps(d, indent=2) + "\n" if path.suffix == ".json" else yaml.safe_dump(d, sort_keys=False)
        return atomic_write_text(path, text)

    @classmethod
    def load(cls, path: str | Path) -> SceneSpec:
        path = Path(path)
        try:
            raw = json.loads(path.read_text()) if path.suffix == ".json" else yaml.safe_load(path.read_text())
        except (json.JSONDecodeError, yaml.YAMLError) as e:
            raise SceneError(f"{path}: not valid {path.suffix[1:]} ({e.__class__.__name__})") from None
        try:
            return cls.from_dict(raw)
        except SceneError as e:
            raise SceneError(f"{path}: {e}") from None

    # -- validation ------------------------------------------------------------------------
    def validate(self, cfg: dict[str, Any] | None = None) -> None:
        """Names, relations and statuses; raises :class:`SceneError` on the first problem."""
        from sim.objects import instance_symbol

        cfg = cfg or load_scene_config()
        onto = default_ontology()
        movables, fixtures = set(onto.kinds["movable"]), set(onto.kinds["fixture"])
        receptacles = set(onto.group("receptacle"))
        colours = set(cfg["colours"])
        for name, f in self.fixtures.items():
            if name not in fixtures:
                raise SceneError(f"unknown fixture {name!r}; fixtures are {sorted(fixtures)}")
            if f.colour is not None and f.colour not in colours:
                raise SceneError(f"fixture {name!r}: unknown colour {f.colour!r}")
            if f.open and name not in onto.group("openable"):
                raise SceneError(f"fixture {name!r} cannot start open: it is not openable")
            if f.slot is not None and not 0 <= f.slot < len(cfg["slots"]):
                raise SceneError(f"fixture {name!r}: slot {f.slot} out of range 0..{len(cfg['slots']) - 1}")
        slots = [f.slot for f in self.fixtures.values() if f.slot is not None and f.pose is None]
        if len(slots) != len(set(slots)):
            raise SceneError(f"two fixtures share a slot: {sorted(s for s in slots if slots.count(s) > 1)}")
        ids = [o.id for o in self.objects]
        dup = sorted({i for i in ids if ids.count(i) > 1})
        if dup:
            raise SceneError(f"object ids listed twice: {dup} (name more of a kind cup, cup_2, ...)")
        by_id = {o.id: o for o in self.objects}
        for o in self.objects:
            sym = instance_symbol(o.id)
            if sym not in movables:
                raise SceneError(f"unknown object {o.id!r}; movable objects are {sorted(movables)}")
            if o.colour is not None and o.colour not in colours:
                raise SceneError(f"object {o.id!r}: unknown colour {o.colour!r}")
            if (o.on is None) == (o.under is None):
                raise SceneError(f"object {o.id!r} needs exactly one of 'on' (a receptacle) or 'under' (a cup)")
            if o.on is not None:
                target_sym = instance_symbol(o.on)
                if target_sym not in receptacles:
                    raise SceneError(f"object {o.id!r} placed in {o.on!r}, which is not a receptacle")
                if target_sym in movables and o.on not in by_id:
                    raise SceneError(f"object {o.id!r} placed on {o.on!r}, which is not in the scene's objects")
                if o.on == o.id:
                    raise SceneError(f"object {o.id!r} placed on itself")
            if o.under is not None:
                if instance_symbol(o.under) not in onto.group("no_bottom"):
                    raise SceneError(f"object {o.id!r} under {o.under!r}: only a cup can cover an object")
                if o.under not in by_id:
                    raise SceneError(f"object {o.id!r} under {o.under!r}, which is not in the scene's objects")
        for o in self.objects:  # support chains end on a fixture, without cycles
            seen, cur = {o.id}, o
            while True:
                nxt = cur.on if cur.on is not None else cur.under
                if nxt not in by_id:
                    break
                if nxt in seen:
                    raise SceneError(f"object {o.id!r}: placement cycle through {sorted(seen)}")
                seen.add(nxt)
                cur = by_id[nxt]
        covered = [o.under for o in self.objects if o.under is not None]
        twice = sorted({c for c in covered if covered.count(c) > 1})
        if twice:
            raise SceneError(f"cup {twice[0]!r} covers more than one object")

    def support_of(self, obj_id: str) -> str:
        """The fixture an object ultimately rests on/in (through plates, bowls and cups)."""
        by_id = {o.id: o for o in self.objects}
        cur = obj_id
        while cur in by_id:
            o = by_id[cur]
            cur = o.on if o.on is not None else o.under
        return cur


# -- sampler ------------------------------------------------------------------------------
@dataclass
class SceneGeometry:
    """Sizes the sampler needs to keep a draw placeable: object (radius, height), region half-extents."""

    objects: dict[str, tuple[float, float]]
    regions: dict[str, tuple[float, float, float]]

    def fits(self, obj: str, region: str, container: bool = True) -> bool:
        r, h = self.objects[obj]
        hx, hy, hz = self.regions[region]
        return (h < 2 * hz or not container) and r < min(hx, hy) - 0.01

    def footprint(self, obj: str) -> float:
        return (2 * self.objects[obj][0]) ** 2

    def area(self, region: str) -> float:
        hx, hy, _ = self.regions[region]
        return 4 * hx * hy


def fixture_footprint(cfg: dict[str, Any], name: str, swing: bool = False) -> tuple[float, float, float]:
    """(back, front, half width) of a fixture's floor footprint in its own frame (front is +x).

    ``swing``: the front reaches as far as the part that opens does: a door leaf (its width, the
    leaf standing out at its open angle, and ``sampler.handle_out`` to the side for its handle) or
    a drawer's travel. The sizes are conf ``fixtures:``,
    as the builders in :mod:`sim.fixtures` use them (a lamp stands on a 0.3 m disc).
    """
    dims = cfg["fixtures"][name]
    width = float(dims.get("width", LAMP_BASE)) + float(dims.get("panel", 0.0))  # a device's side panel
    depth = float(dims.get("depth", width))
    front, half = depth / 2, width / 2
    if swing and "open_angle" in dims:
        front += width
        half += float(cfg["sampler"].get("handle_out", 0.0))  # the open leaf's handle faces sideways
    elif swing and "travel" in dims:
        front += float(dims["travel"])
    return -depth / 2, front, half


#: diameter of a floor lamp's base disc (m), the lamp's footprint
LAMP_BASE = 0.3


def _rectangle(cfg: dict[str, Any], name: str, x: float, y: float, swing: bool) -> np.ndarray:
    """The footprint's four corners in the room, for the fixture at (x, y) facing the room centre."""
    back, front, half = fixture_footprint(cfg, name, swing)
    yaw = float(np.arctan2(-y, -x))
    c, s = np.cos(yaw), np.sin(yaw)
    local = np.array([(back, -half), (front, -half), (front, half), (back, half)])
    return np.array([x, y]) + local @ np.array([[c, s], [-s, c]])


@functools.lru_cache(maxsize=8)
def _clash_table(key: str) -> np.ndarray:
    """[fixture a, slot i, fixture b, slot j]: whether a at slot i and b at slot j clash, for the conf
    serialised in ``key``: their bodies overlap, or one's opening door or drawer would sweep into the
    other's body, nearer than ``sampler.fixture_clearance``. Separating axes, vectorised over all
    pairs (computed once per conf)."""
    cfg = json.loads(key)
    names, slots = list(cfg["fixtures"]), cfg["slots"]
    clear = float(cfg["sampler"].get("fixture_clearance", 0.0))
    body = np.array([[_rectangle(cfg, n, *xy, swing=False) for xy in slots] for n in names])  # F S 4 2
    sweep = np.array([[_rectangle(cfg, n, *xy, swing=True) for xy in slots] for n in names])
    F, S = len(names), len(slots)

    def apart(a: np.ndarray, b: np.ndarray) -> np.ndarray:  # (N 4 2), (M 4 2) -> N M
        def normals(p: np.ndarray) -> np.ndarray:
            e = np.roll(p, -1, axis=1) - p
            n = np.stack([-e[..., 1], e[..., 0]], axis=-1)
            return n / np.linalg.norm(n, axis=-1, keepdims=True)

        out = np.zeros((len(a), len(b)), bool)
        for axes, a_side in ((normals(a), True), (normals(b), False)):
            # projections of both polygons on each edge normal of one of them
            if a_side:
                pa = np.einsum("nkd,ncd->nkc", axes, a)[:, None]  # N 1 4axes 4pts
                pb = np.einsum("nkd,mcd->nmkc", axes, b)
            else:
                pa = np.einsum("mkd,ncd->nmkc", axes, a)
                pb = np.einsum("mkd,mcd->mkc", axes, b)[None]
            sep = (pa.max(-1) + clear <= pb.min(-1)) | (pb.max(-1) + clear <= pa.min(-1))
            out |= sep.any(-1)
        return out

    b2, s2 = body.reshape(F * S, 4, 2), sweep.reshape(F * S, 4, 2)
    clash = ~(apart(s2, b2) & apart(b2, s2))
    return clash.reshape(F, S, F, S)


def sample_scene(
    seed: int,
    cfg: dict[str, Any] | None = None,
    geometry: SceneGeometry | None = None,
    pool: dict[str, int] | None = None,
    attempt: int = 0,
) -> SceneSpec:
    """A random, valid scene for ``seed``: the same seed always gives the same spec.

    With ``geometry`` the draw keeps every object placeable (it fits its region, and no region
    is filled beyond ``sampler.max_fill`` of its area); ``attempt`` > 0 redraws the same seed.
    """
    from sim.objects import instance_names, instance_symbol

    cfg = cfg or load_scene_config()
    s = cfg["sampler"]
    rng = np.random.default_rng([seed, attempt] if attempt else seed)
    names = list(cfg["fixtures"])
    slot_ids = list(range(len(names)))
    if s["shuffle_layout"]:  # a permutation of the slots where no fixture is in another's way
        key = json.dumps({"fixtures": cfg["fixtures"], "slots": cfg["slots"], "sampler": s})  # keeps the order
        clash = _clash_table(key)
        f = np.arange(len(names))
        upper = f[:, None] < f[None, :]
        for _ in range(int(s["layout_tries"])):
            slot_ids = [int(i) for i in rng.permutation(len(cfg["slots"]))[: len(names)]]
            if not (
                clash[f[:, None], np.array(slot_ids)[:, None], f[None, :], np.array(slot_ids)[None, :]] & upper
            ).any():
                break
        else:
            raise SceneError(
                f"seed {seed}: no layout of {len(names)} fixtures over {len(cfg['slots'])} slots without a clash "
                f"in {s['layout_tries']} draws; add slots or raise sampler.layout_tries in conf/scene"
            )
    colours = list(cfg["colours"])
    attrs = default_ontology().attributes.get("object_colours", {})
    fixtures = {}
    for name, slot in zip(names, slot_ids, strict=False):
        allowed = attrs.get(name)
        colour = str(rng.choice(allowed)) if allowed else cfg["default_colours"].get(name)
        is_open = name in default_ontology().group("openable") and rng.random() < s["p_door_open"]
        fixtures[name] = FixtureSpec(slot=int(slot), colour=colour, open=bool(is_open))

    pool_ids = instance_names(pool or cfg["pool"])
    lo, hi = s["n_objects"]
    n = int(rng.integers(lo, hi + 1))
    chosen = [pool_ids[i] for i in sorted(rng.choice(len(pool_ids), size=min(n, len(pool_ids)), replace=False))]
    capacity = dict(cfg["capacity"])
    load = dict.fromkeys(names, 0)
    used = dict.fromkeys(names, 0.0)
    objects: list[ObjectSpec] = []
    cups = [c for c in chosen if instance_symbol(c) == "cup"]
    covered_by: dict[str, str] = {}
    # a coverable object (or a smaller cup) goes under a larger cup
    for cup in sorted(cups, key=lambda c: -int(c.rpartition("_")[2]) if c != "cup" else 0):
        if rng.random() >= s["p_under_cup"]:
            continue
        cands = [
            c
            for c in chosen
            if c not in covered_by
            and c != cup
            and c not in covered_by.values()
            and (instance_symbol(c) in s["coverable"] or (instance_symbol(c) == "cup" and c < cup and cup != "cup"))
        ]
        if cands:
            covered_by[str(rng.choice(cands))] = cup
    for inst in chosen:
        sym = instance_symbol(inst)
        colour = None
        allowed = attrs.get(sym)
        if sym not in ("bread", "can", "cereal", "milk", "lemon", "bottle") and rng.random() < s["p_recolour"]:
            colour = str(rng.choice(allowed or colours))
        spec = ObjectSpec(
            id=inst,
            colour=colour,
            broken=bool(rng.random() < s["p_broken"]),
            dirty=bool(rng.random() < s["p_dirty"]),
        )
        if inst in covered_by:
            spec.under = covered_by[inst]
        else:
            options = (
                list(s["containers"]) if rng.random() < s["p_inside_closed"] and inst not in covered_by.values() else []
            )
            options = [c for c in options if geometry is None or geometry.fits(inst, c)] or list(s["surfaces"])
            options = [o for o in options if load[o] < capacity.get(o, 4)]
            if geometry is not None:
                options = [
                    o
                    for o in options
                    if geometry.fits(inst, o, o in s["containers"])
                    and used[o] + geometry.footprint(inst) <= s["max_fill"] * geometry.area(o)
                ]
            if not options:
                raise SceneError(f"seed {seed}: no receptacle left with room for {inst!r}")
            spec.on = str(rng.choice(options))
            load[spec.on] += 1
            used[spec.on] += geometry.footprint(inst) if geometry is not None else 0.0
        objects.append(spec)
    # a container that holds something starts closed, so the object is hidden
    for o in objects:
        if o.on in fixtures and o.on in s["containers"]:
            fixtures[o.on].open = False
    spec = SceneSpec(fixtures, objects, powered=bool(rng.random() >= s["p_unpowered"]), seed=seed)
    spec.validate(cfg)
    return spec
