"""Missions of every type in ONTOLOGY.md, sampled for a scene, and the expert that completes them.

::

    world = World(seed=0)
    mission = sample_mission(world, "heat_deliver", seed=12)   # resets the world to the mission's scene
    episode = run_expert(world, mission)                       # executes through World.execute
    episode.success, episode.actions                           # goal predicates hold; [[action, symbol], ...]

A :class:`Mission` names its target instance, destination, device and colour, and its goal as
predicates over :func:`sim.state.predicates` (``("heated", "bread")``, ``("on", "bread", "table")``,
``("powered",)``). Sampling is seeded: ``sample_mission(world, type, seed)`` starts from
``sample_scene(seed)`` and, when that scene cannot host the mission (no liquid container for a
fill, the power already on for power_restore, nothing hidden for find_hidden), adjusts a copy of
the spec deterministically (adds an object, cuts the power, hides the target) and resets the
world to it. ``mission.scene`` is the spec the episode ran in.

The expert plans step by step from the world state: it restores the power first when a powered
device is needed and the fuse box lever is down (the ``power_on`` recipe), opens a closed
container before taking something out of it (and closes it after), lifts covering cups, clears
a capacity-one device that holds something else, and otherwise follows the ontology recipes
(``heat``, ``chill``, ``repair``, ``recolour``, ``fill``, ``clean``, ``put_away``, ``put_on``,
``pour_into``, ``power_on``). ``find_hidden`` searches the closed containers and cups in a seeded
order, opening (and closing again) each or lifting the cup, until the target turns up. Each step
goes through ``World.execute``; an episode is kept (``success``) only if every goal holds at the end.
"""

from __future__ import annotations

import copy
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from sim import state as st
from sim.objects import instance_symbol
from sim.scene import FixtureSpec, ObjectSpec, SceneError, SceneSpec

if TYPE_CHECKING:  # pragma: no cover
    from sim.world import StepResult, World

MISSION_TYPES = (
    "pickup_deliver",
    "insert_in_device",
    "toggle_device",
    "heat_deliver",
    "chill_deliver",
    "repair_deliver",
    "color_deliver",
    "fill_deliver",
    "clean_deliver",
    "pour_container",
    "power_restore",
    "find_hidden",
)
#: Where delivered objects end up; the first list is also used to park what a device held.
DELIVERY_SURFACES = ("table", "counter", "shelf")
INSERT_DEVICES = ("cabinet", "drawer", "microwave", "fridge", "time_machine")
TOGGLE_DEVICES = ("lamp", "sink")
RECOLOUR_BUTTONS = ("red", "green", "blue")
#: Devices that run their recipe with the door shut: mission type -> (recipe, device).
DEVICE_MISSIONS = {
    "heat_deliver": ("heat", "microwave", "heated"),
    "chill_deliver": ("chill", "fridge", "chilled"),
    "repair_deliver": ("repair", "time_machine", "repaired"),
}
#: Kept out of container missions: in fast fidelity a plate placed in a container settles through its
#: floor (sim.world issue), so the goal predicate would never hold.
NOT_IN_CONTAINERS = ("plate",)
OPEN_CONTAINERS = ("trash_can",)  # same for these open bins
MAX_ADJUST_TRIES = 8
MAX_SEARCH_PLACES = 3


class MissionUnavailable(ValueError):
    """The scene cannot host the mission, even after adjusting it; one line says why."""


class PlanFailed(RuntimeError):
    """A step the expert planned did not succeed; carries the step's status."""

    def __init__(self, action: str, target: str, status: str, message: str):
        super().__init__(f"{action} {target}: {status} ({message})")
        self.status = status


# -- missions -----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Goal:
    """A predicate that must hold (``holds=True``) or must not hold at the end."""

    predicate: tuple[str, ...]
    holds: bool = True

    def met(self, predicates: set[tuple[str, ...]]) -> bool:
        return (self.predicate in predicates) == self.holds


@dataclass
class Mission:
    type: str
    seed: int
    scene: SceneSpec
    goals: list[Goal]
    target: str | None = None  # instance id of the object the mission is about
    destination: str | None = None  # receptacle instance it must end in/on
    device: str | None = None  # fixture the mission works with
    colour: str | None = None  # colour_deliver: the colour to paint
    source: str | None = None  # where the target started (receptacle, or the covering cup)
    source_relation: str | None = None  # "on", "inside" or "under"
    target_colour: str | None = None  # the target's colour at the start (for language)
    adjusted: list[str] = field(default_factory=list)  # how the sampled scene was changed

    def unmet(self, predicates: list[tuple[str, ...]]) -> list[Goal]:
        have = set(predicates)
        return [g for g in self.goals if not g.met(have)]

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["scene"] = self.scene.to_dict()
        d["goals"] = [{"predicate": list(g.predicate), "holds": g.holds} for g in self.goals]
        return d


def relation_for(receptacle: str) -> str:
    """The predicate a resting place gives: ``inside`` a container or bowl, ``on`` anything else."""
    return "inside" if receptacle in st.CONTAINERS or instance_symbol(receptacle) == "bowl" else "on"


def _free_to_take(world: World, obj: str) -> bool:
    """Nothing rests on/under it and it does not cover anything: picking it up disturbs nothing."""
    if st.covering_cup(world, obj) is not None:
        return False
    if instance_symbol(obj) in ("bowl", "plate") and st.contents(world, obj):
        return False
    return not (instance_symbol(obj) == "cup" and any(st.cup_covers(world, obj, o) for o in world.active))


def _fits(world: World, obj: str, receptacle: str) -> bool:
    if receptacle in st.CONTAINERS and instance_symbol(obj) in NOT_IN_CONTAINERS:
        return False
    return receptacle in world.geometry.regions and world.geometry.fits(obj, receptacle)


def _fits_on_plate(world: World, obj: str, plate: str) -> bool:
    """Procedural objects narrower than the plate stay on it; robosuite's meshes slide off in fast fidelity."""
    from sim.objects import ROBOSUITE_OBJECTS

    r_obj, r_plate = world.geometry.objects[obj][0], world.geometry.objects[plate][0]
    return instance_symbol(obj) not in ROBOSUITE_OBJECTS and r_obj < r_plate


def _addressable(world: World, obj: str) -> bool:
    """``cup`` names both an instance and the symbol; with ``cup_2`` present the world picks the nearer one,
    so the expert works only with instances it can name exactly."""
    sym = instance_symbol(obj)
    return obj != sym or not any(instance_symbol(o) == sym and o != obj for o in world.active)


def _has_room(world: World, receptacle: str) -> bool:
    cap = world.cfg["capacity"].get(instance_symbol(receptacle))
    return cap is None or len(st.contents(world, receptacle)) < cap


def preposition(receptacle: str | None) -> str:
    """How language puts something there: "in" a container, bowl, bin or sink, "on" anything else."""
    if receptacle is None:
        return "on"
    return "in" if relation_for(receptacle) == "inside" or receptacle in ("trash_can", "sink") else "on"


class _Sampler:
    """Seeded choices for one mission; ``spec`` is a working copy the sampler may adjust."""

    def __init__(self, world: World, mission_type: str, seed: int):
        self.world, self.type, self.seed = world, mission_type, seed
        self.rng = np.random.default_rng([seed, MISSION_TYPES.index(mission_type), 9])
        world.reset(seed)
        self.spec: SceneSpec = copy.deepcopy(world.spec)
        self.adjusted: list[str] = []

    def choice(self, options: list[str] | tuple[str, ...]) -> str:
        if not options:
            raise MissionUnavailable(f"{self.type} seed {self.seed}: nothing to choose from")
        return str(options[int(self.rng.integers(len(options)))])

    def candidates(self, symbols: tuple[str, ...] | None = None, fits: str | None = None) -> list[str]:
        w = self.world
        out = [
            o
            for o in sorted(w.active)
            if _free_to_take(w, o)
            and _addressable(w, o)
            and (symbols is None or instance_symbol(o) in symbols)
            and (fits is None or _fits(w, o, fits))
            and (fits is None or st.location_of(w, o) != (relation_for(fits), fits))
            # room for it there now (a capacity-one device is cleared by the expert first)
            and (fits is None or fits in w.cfg["capacity"] or w.free_spot(fits, o) is not None)
        ]
        return out

    def apply(self, why: str) -> None:
        self.world.reset(self.spec)
        self.adjusted.append(why)

    def add_object(self, symbols: tuple[str, ...], fits: str | None = None) -> str:
        """Add an unused pool instance of one of ``symbols`` on a delivery surface; returns its id."""
        used = {o.id for o in self.spec.objects}
        pool = [s for s in symbols if s not in used and s in self.world.env.movables]
        pool = [s for s in pool if fits is None or _fits(self.world, s, fits)]
        base = copy.deepcopy(self.spec)
        for _ in range(MAX_ADJUST_TRIES):
            inst = self.choice(pool)
            surface = self.choice(DELIVERY_SURFACES)
            self.spec = copy.deepcopy(base)
            self.spec.objects.append(ObjectSpec(id=inst, on=surface))
            try:
                self.apply(f"added {inst} on the {surface}")
                return inst
            except SceneError:
                continue
        self.spec = base
        self.world.reset(base)
        raise MissionUnavailable(f"{self.type} seed {self.seed}: no room to add one of {list(symbols)}")

    def pick_target(self, symbols: tuple[str, ...] | None = None, fits: str | None = None) -> str:
        cands = self.candidates(symbols, fits)
        if not cands:
            return self.add_object(symbols or tuple(self.world.onto.kinds["movable"]), fits)
        return self.choice(cands)

    def destination(self, target: str, options: tuple[str, ...] = DELIVERY_SURFACES) -> str:
        here = st.location_of(self.world, target)
        dests = [d for d in options if here is None or d != here[1]]
        return self.choice(dests)


def _describe_start(world: World, mission: Mission) -> None:
    if mission.target is None:
        return
    cup = st.covering_cup(world, mission.target)
    if cup is not None:
        mission.source, mission.source_relation = cup, "under"
    else:
        loc = st.location_of(world, mission.target)
        if loc is not None:
            mission.source_relation, mission.source = loc
    mission.target_colour = st.colour_of(world, mission.target)


def sample_mission(world: World, mission_type: str, seed: int) -> Mission:
    """A mission of ``mission_type`` for scene ``seed``; the world is left reset to ``mission.scene``."""
    if mission_type not in MISSION_TYPES:
        raise ValueError(f"unknown mission type {mission_type!r}; choose one of {list(MISSION_TYPES)}")
    s = _Sampler(world, mission_type, seed)
    w = world
    m = Mission(mission_type, seed, s.spec, goals=[])
    if mission_type == "pickup_deliver":
        m.target = s.pick_target()
        # plates only: objects set into a bowl slip through its floor in fast fidelity (sim.world issue)
        plates = [
            o for o in s.candidates(("plate",)) if o != m.target and _has_room(w, o) and _fits_on_plate(w, m.target, o)
        ]
        bins = OPEN_CONTAINERS if instance_symbol(m.target) not in NOT_IN_CONTAINERS else ()
        m.destination = s.destination(m.target, DELIVERY_SURFACES + bins + tuple(plates))
        m.goals = [Goal((relation_for(m.destination), m.target, m.destination))]
    elif mission_type == "insert_in_device":
        device = s.choice([d for d in INSERT_DEVICES if d in w.env.fixtures])
        m.target = s.pick_target(fits=device)
        m.device = m.destination = device
        m.goals = [Goal(("inside", m.target, device)), Goal(("closed", device))]
    elif mission_type == "toggle_device":
        m.device = s.choice(TOGGLE_DEVICES)
        m.goals = [Goal(("on", m.device))]
    elif mission_type in DEVICE_MISSIONS:
        _, device, flag = DEVICE_MISSIONS[mission_type]
        m.device = device
        prefer = "broken" if flag == "repaired" else None
        cands = s.candidates(fits=device)
        preferred = [c for c in cands if prefer and w.devices.has(c, prefer)]
        m.target = s.choice(preferred) if preferred else s.pick_target(fits=device)
        m.destination = s.destination(m.target)
        m.goals = [Goal((flag, m.target)), Goal(("on", m.target, m.destination))]
    elif mission_type == "color_deliver":
        m.device = "color_changer"
        m.target = s.pick_target(fits="color_changer")
        current = st.colour_of(w, m.target)
        m.colour = s.choice([c for c in RECOLOUR_BUTTONS if c != current])
        m.destination = s.destination(m.target)
        m.goals = [Goal(("colour", m.target, m.colour)), Goal(("on", m.target, m.destination))]
    elif mission_type in ("fill_deliver", "clean_deliver"):
        m.device = "sink"
        symbols = tuple(w.onto.group("liquid_container")) if mission_type == "fill_deliver" else None
        dirty = [c for c in s.candidates(symbols) if w.devices.has(c, "dirty")]
        m.target = s.choice(dirty) if dirty and mission_type == "clean_deliver" else s.pick_target(symbols)
        m.destination = s.destination(m.target)
        flag = "filled" if mission_type == "fill_deliver" else "cleaned"
        m.goals = [Goal((flag, m.target)), Goal(("on", m.target, m.destination))]
        if mission_type == "clean_deliver":
            m.goals.append(Goal(("dirty", m.target), holds=False))
    elif mission_type == "pour_container":
        liquid = tuple(w.onto.group("liquid_container"))
        m.target = s.pick_target(liquid)
        others = [c for c in s.candidates(liquid) if c != m.target]
        if not others:
            others = [s.add_object(tuple(x for x in liquid if x != instance_symbol(m.target)))]
        m.destination = s.choice(others)
        m.goals = [Goal(("filled", m.destination)), Goal(("filled", m.target), holds=False)]
    elif mission_type == "power_restore":
        m.device = "fuse_box"
        if s.spec.powered:
            s.spec.powered = False
            s.apply("cut the power")
        m.goals = [Goal(("powered",)), Goal(("closed", "fuse_box"))]
    elif mission_type == "find_hidden":
        _sample_hidden(s, m)
    m.scene, m.adjusted = s.spec, s.adjusted
    _describe_start(w, m)
    return m


def _hidden_now(world: World) -> list[str]:
    """Objects inside a closed container or under a cup."""
    out = []
    for o in sorted(world.active):
        loc = st.location_of(world, o)
        in_closed = loc is not None and loc[1] in st.CONTAINERS and st.is_open(world, loc[1]) is False
        if in_closed or st.covering_cup(world, o) is not None:
            out.append(o)
    return out


def _cover_chain(world: World, obj: str) -> list[str]:
    """The cups over ``obj``, innermost first."""
    out: list[str] = []
    cup = st.covering_cup(world, obj)
    while cup is not None and len(out) < 4:
        out.append(cup)
        cup = st.covering_cup(world, cup)
    return out


def _sample_hidden(s: _Sampler, m: Mission) -> None:
    w = s.world
    hidden = [
        o
        for o in _hidden_now(w)
        if not any(st.cup_covers(w, o, x) for x in w.active)
        and all(_addressable(w, c) for c in [o, *_cover_chain(w, o)])
        and (instance_symbol(o) not in NOT_IN_CONTAINERS or st.covering_cup(w, o) is not None)
    ]
    if not hidden:  # hide one: under a cup if the scene has a free one, else in a closed container
        supported = {o.on for o in s.spec.objects} | {o.under for o in s.spec.objects}
        movable = [o.id for o in s.spec.objects if o.id not in supported and instance_symbol(o.id) != "cup"]
        cups = [
            o.id
            for o in s.spec.objects
            if instance_symbol(o.id) == "cup" and o.id not in supported and o.on and _addressable(w, o.id)
        ]
        coverable = [o for o in movable if instance_symbol(o) in w.cfg["sampler"]["coverable"]]
        base = copy.deepcopy(s.spec)
        for _ in range(MAX_ADJUST_TRIES):
            s.spec = copy.deepcopy(base)
            by_id = {o.id: o for o in s.spec.objects}
            if cups and coverable and s.rng.random() < 0.5:
                obj, cup = s.choice(coverable), s.choice(cups)
                by_id[obj].on, by_id[obj].under, by_id[obj].xy = None, cup, None
                why = f"hid {obj} under {cup}"
            else:
                obj = s.choice(movable)
                boxes = [c for c in INSERT_DEVICES if _fits(w, obj, c)]
                box = s.choice(boxes)
                if any(o.on == box for o in s.spec.objects if o.id != obj) and box in ("microwave", "time_machine"):
                    continue
                by_id[obj].on, by_id[obj].under, by_id[obj].xy = box, None, None
                s.spec.fixtures.setdefault(box, FixtureSpec()).open = False
                why = f"hid {obj} in the closed {box}"
            try:
                s.apply(why)
                hidden = [obj]
                break
            except SceneError:
                continue
        else:
            s.spec = base
            w.reset(base)
            raise MissionUnavailable(f"find_hidden seed {s.seed}: could not hide anything in this scene")
    m.target = s.choice(hidden)
    m.destination = s.destination(m.target)
    m.goals = [Goal(("on", m.target, m.destination))]


# -- the expert -----------------------------------------------------------------------------
class StepRecorder(Protocol):
    """Called around every executed step (the LeRobot exporter records frames through this)."""

    def before_step(self, world: World, action: str, target: str) -> None: ...

    def after_step(self, world: World, result: StepResult) -> None: ...


@dataclass
class Step:
    action: str
    target: str  # the instance the world acted on (button_red, cup_2)
    symbol: str  # the ontology symbol written in datasets (button, cup)
    status: str
    message: str = ""


@dataclass
class Episode:
    mission: Mission
    steps: list[Step]
    success: bool
    failure: str = ""  # why it was not kept: a failed step or the unmet goals
    predicates_start: list[tuple[str, ...]] = field(default_factory=list)
    predicates_end: list[tuple[str, ...]] = field(default_factory=list)

    @property
    def actions(self) -> list[list[str]]:
        return [[s.action, s.symbol] for s in self.steps]


class Expert:
    """Plans and executes one mission; every step goes through ``World.execute``."""

    def __init__(self, world: World, mission: Mission, recorder: StepRecorder | None = None):
        self.world, self.mission, self.recorder = world, mission, recorder
        self.steps: list[Step] = []
        self.rng = np.random.default_rng([mission.seed, MISSION_TYPES.index(mission.type), 17])

    # primitives ------------------------------------------------------------------------------
    def do(self, action: str, target: str) -> None:
        if self.recorder is not None:
            self.recorder.before_step(self.world, action, target)
        result = self.world.execute([(action, target)])[0]
        if self.recorder is not None:
            self.recorder.after_step(self.world, result)
        symbol = target if target in self.world.onto.object_index else instance_symbol(target)
        self.steps.append(Step(action, target, symbol, result.status, result.message))
        if not result.success:
            raise PlanFailed(action, target, result.status, result.message)
        if result.resolved is not None and result.resolved != target and target in self.world.env.movables:
            raise PlanFailed(action, target, "TargetInaccessible", f"the world acted on {result.resolved} instead")

    def is_open(self, fixture: str) -> bool:
        return bool(st.is_open(self.world, fixture))

    def recipe(self, name: str, bindings: dict[str, str], skip: tuple[str, ...] = ()) -> None:
        """Run an ontology recipe with instance bindings; steps named in ``skip`` (``pickup``) are left out."""
        for action, target in self.world.onto.expand(name, bindings):
            if action in skip:
                continue
            if action == "open" and self.is_open(target):
                continue
            if action == "toggle" and target == "button":
                target = f"button_{self.mission.colour}"
            self.do(action, target)

    # behaviours --------------------------------------------------------------------------------
    def ensure_power(self) -> None:
        if not st.is_powered(self.world):
            self.recipe("power_on", {})

    def uncover(self, obj: str) -> None:
        """Lift the cup over ``obj`` (and any cup over that one) and set it down beside."""
        cup = st.covering_cup(self.world, obj)
        if cup is None:
            return
        self.uncover(cup)
        support = _support_fixture(self.world, cup)
        self.do("goto", cup)
        self.do("pickup", cup)
        self.do("place", support)

    def fetch(self, obj: str) -> None:
        """Go to ``obj``, open what encloses it, pick it up, close again."""
        w = self.world
        if w.held == obj:
            return
        self.uncover(obj)
        loc = st.location_of(w, obj)
        box = loc[1] if loc is not None and loc[1] in st.CONTAINERS else None
        if box is None:
            self.do("goto", obj)
            self.do("pickup", obj)
            return
        self.do("goto", box)
        opened = not self.is_open(box)
        if opened:
            self.do("open", box)
        self.do("pickup", obj)
        if opened:
            self.do("close", box)

    def clear(self, device: str) -> None:
        """A capacity-one device that holds something else: take it out and set it on a surface."""
        w = self.world
        cap = w.cfg["capacity"].get(device)
        occupants = [o for o in st.contents(w, device) if o != self.mission.target]
        if cap is None or len(st.contents(w, device)) < cap or not occupants:
            return
        self.fetch(occupants[0])
        surface = next(s for s in DELIVERY_SURFACES if s != self.mission.destination)
        self.do("goto", surface)
        self.do("place", surface)

    def deliver(self, obj: str, dest: str) -> None:
        w = self.world
        if w.held != obj:
            self.fetch(obj)
        if dest in st.CONTAINERS:
            self.recipe("put_away", {"X": obj, "R": dest}, skip=("pickup",))
        else:
            self.recipe("put_on", {"X": obj, "R": dest}, skip=("pickup",))

    def take_out(self, obj: str, box: str) -> None:
        """At an enclosing device: open it, pick ``obj`` up, close it (the bring_from recipe, no goto)."""
        if not self.is_open(box):
            self.do("open", box)
        self.do("pickup", obj)
        self.do("close", box)

    def search(self, obj: str) -> None:
        """find_hidden: visit closed containers and cups in a seeded order until ``obj`` turns up."""
        w = self.world
        cup = st.covering_cup(w, obj)
        loc = st.location_of(w, obj)
        outer = cup
        while outer is not None and st.covering_cup(w, outer) is not None:
            outer = st.covering_cup(w, outer)
        true_place = outer if outer is not None else (loc[1] if loc is not None else None)
        closed = [c for c in st.CONTAINERS if c in w.env.fixtures and not self.is_open(c)]
        cups = [c for c in sorted(w.active) if instance_symbol(c) == "cup" and st.covering_cup(w, c) is None]
        cups = [c for c in cups if any(st.cup_covers(w, c, o) for o in w.active) and _addressable(w, c)]
        decoys = [p for p in closed + cups if p != true_place]
        self.rng.shuffle(decoys)
        places = decoys[: MAX_SEARCH_PLACES - 1]
        places.insert(int(self.rng.integers(len(places) + 1)), str(true_place))
        for place in places:
            if place in st.CONTAINERS:
                self.do("goto", place)
                self.do("open", place)
                if obj in st.contents(w, place):
                    self.do("pickup", obj)
                    self.do("close", place)
                    return
                self.do("close", place)
            else:
                hidden_under = [o for o in w.active if st.covering_cup(w, o) == place]  # directly under it
                support = _support_fixture(w, place)
                self.do("goto", place)
                self.do("pickup", place)
                self.do("place", support)
                while hidden_under:  # a cup under the cup: lift that one too
                    inner = hidden_under[0]
                    if inner == obj:
                        self.do("pickup", obj)
                        return
                    hidden_under = [o for o in w.active if st.covering_cup(w, o) == inner]
                    self.do("pickup", inner)
                    self.do("place", support)
                if w.held == obj:
                    return
        raise PlanFailed("search", obj, "TargetInaccessible", f"{obj} was not found in {places}")

    # missions ---------------------------------------------------------------------------------
    def run(self) -> None:
        m, w = self.mission, self.world
        t = m.target
        if m.type == "pickup_deliver":
            self.deliver(t, m.destination)
        elif m.type == "insert_in_device":
            if m.destination in w.cfg["capacity"]:
                self.clear(m.destination)
            self.deliver(t, m.destination)
        elif m.type == "toggle_device":
            if m.device in w.cfg["powered_devices"]:
                self.ensure_power()
            self.do("goto", m.device)
            self.do("toggle", m.device)
        elif m.type in DEVICE_MISSIONS:
            recipe, device, _ = DEVICE_MISSIONS[m.type]
            self.ensure_power()
            self.clear(device)
            self.fetch(t)
            self.recipe(recipe, {"X": t}, skip=("pickup",))
            self.take_out(t, device)
            self.deliver(t, m.destination)
        elif m.type == "color_deliver":
            self.ensure_power()
            self.clear("color_changer")
            self.fetch(t)
            self.recipe("recolour", {"X": t}, skip=("pickup",))
            self.do("pickup", t)
            self.deliver(t, m.destination)
        elif m.type in ("fill_deliver", "clean_deliver"):
            self.fetch(t)
            self.recipe("fill" if m.type == "fill_deliver" else "clean", {"X": t}, skip=("pickup",))
            self.deliver(t, m.destination)
        elif m.type == "pour_container":
            self.fetch(t)
            if not w.devices.has(t, "filled"):
                self.recipe("fill", {"X": t}, skip=("pickup",))
            self.recipe("pour_into", {"X": t, "Y": m.destination}, skip=("pickup",))
        elif m.type == "power_restore":
            self.recipe("power_on", {})
        elif m.type == "find_hidden":
            self.search(t)
            self.deliver(t, m.destination)
        else:  # pragma: no cover - sample_mission rejects unknown types
            raise ValueError(m.type)


def _support_fixture(world: World, obj: str) -> str:
    """The fixture ``obj`` rests on (through plates, bowls and covering cups); ``table`` if unknown."""
    cur: str | None = obj
    for _ in range(6):
        if cur is None or cur in world.env.fixtures:
            break
        cup = st.covering_cup(world, cur)
        loc = st.location_of(world, cur)
        cur = cup if cup is not None else (loc[1] if loc is not None else None)
    return cur if cur in world.env.fixtures and world.onto.is_afforded("place", cur) else "table"


def run_expert(world: World, mission: Mission, recorder: StepRecorder | None = None) -> Episode:
    """Reset to the mission's scene, plan and execute; ``success`` only if every goal holds at the end."""
    world.reset(mission.scene)
    start = world.predicates()
    expert = Expert(world, mission, recorder)
    failure = ""
    try:
        expert.run()
    except PlanFailed as e:
        failure = str(e)
    end = world.predicates()
    unmet = mission.unmet(end)
    if not failure and unmet:
        failure = "goal not met: " + ", ".join(("" if g.holds else "not ") + " ".join(g.predicate) for g in unmet)
    return Episode(mission, expert.steps, not failure, failure, start, end)


_TASKS = {
    "pickup_deliver": "put the {X} {P} the {R}",
    "insert_in_device": "put the {X} in the {R} and close it",
    "toggle_device": "turn on the {D}",
    "heat_deliver": "heat the {X} and put it {P} the {R}",
    "chill_deliver": "chill the {X} and put it {P} the {R}",
    "repair_deliver": "repair the {X} and put it {P} the {R}",
    "color_deliver": "make the {X} {C} and put it {P} the {R}",
    "fill_deliver": "fill the {X} with water and put it {P} the {R}",
    "clean_deliver": "clean the {X} and put it {P} the {R}",
    "pour_container": "pour water from the {X} into the {R}",
    "power_restore": "restore the power",
    "find_hidden": "find the {X} and put it {P} the {R}",
}


def describe(mission: Mission) -> str:
    """One plain sentence for the mission (the LeRobot task); varied wording lives in augment.trajectory."""

    def name(inst: str | None) -> str:
        return instance_symbol(inst).replace("_", " ") if inst else ""

    return _TASKS[mission.type].format(
        X=name(mission.target),
        R=name(mission.destination),
        D=name(mission.device),
        C=mission.colour or "",
        P=preposition(mission.destination),
    )
