"""Exploration metrics over seeded scene suites, and the ground-truth ACSG they compare against.

Suites (each a list of :class:`sim.scene.SceneSpec` drawn from a seed): ``drawers`` (things in
the drawer), ``doors`` (things behind doors), ``drawers_and_doors``, ``recursive`` (a cup under a
cup, a cup covering something inside a container), ``obstruction`` (an object on a table in
front of the microwave blocks its door), ``intervention`` (after exploring, a person adds,
removes or moves an object; the explorer updates its graph).

Per scene: success (final ACSG equals the ground truth), object recovery (hidden objects found /
hidden), state recovery (openable fixtures and objects back in their initial state), unexplored
space (closed containers and covers never looked into), graph edit distance to the ground truth
(labelled node and typed edge symmetric difference), interactions vs the minimum (open + close
per closed openable, four per cover or blocker: pick, place idle, pick, place back).
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from runtime.explore import world_rules as wr
from runtime.explore.acsg import ActionConditionedSceneGraph, action_id
from runtime.explore.explorer import Explorer, load_explore_config
from runtime.explore.perception import part_label
from sim import state as st
from sim.objects import instance_symbol
from sim.ontology import default_ontology
from sim.scene import FixtureSpec, ObjectSpec, SceneError, SceneSpec, sample_scene

SUITES = ("drawers", "doors", "drawers_and_doors", "recursive", "obstruction", "intervention")
SMALL = ("tape", "lemon", "apple", "spoon")
DOOR_CONTAINERS = ("cabinet", "fridge", "microwave", "time_machine")
VISIBLE = ("mug", "bowl", "bread", "can", "milk", "cereal", "bottle", "banana")  # no plate: it sinks into tops (sim)
SURFACES = ("table", "counter", "shelf")


# -- ground truth --------------------------------------------------------------------------------------
def part_owner(part: str, fixtures: list[str]) -> str | None:
    if part.startswith("button_"):
        return "color_changer"
    if part == "lever":
        return "fuse_box"
    for f in sorted(fixtures, key=len, reverse=True):
        if part.startswith(f + "_"):
            return f
    return None


def innermost_cup(world: Any, obj: str) -> str | None:
    """The cup directly over ``obj`` (``sim.state.covering_cup`` of the unwrapped world)."""
    return st.covering_cup(wr.unwrap(world), obj)


def ground_truth_acsg(world: Any, part_ids: list[str], closed: set[str] | None = None) -> ActionConditionedSceneGraph:
    """The ACSG an ideal explorer builds for the world as it is now (``closed``: openables to look into)."""
    w = wr.unwrap(world)
    onto = default_ontology()
    g = ActionConditionedSceneGraph()
    fixtures = list(w.env.fixtures)
    for f in fixtures:
        g.add_object(f, f, "fixture")
    for p in part_ids:
        if p in fixtures or p in w.env.movables:
            continue
        owner = part_owner(p, fixtures)
        g.add_object(p, part_label(p), "part")
        if owner is not None:
            g.add_edge(p, owner, "belongs_to")
    for o in sorted(w.active):
        g.add_object(o, instance_symbol(o), "movable")
    for pred in st.predicates(w):
        if pred[0] in ("on", "inside") and len(pred) == 3 and pred[1] in w.active:
            g.add_edge(pred[1], pred[2], pred[0])
    cover = {o: innermost_cup(w, o) for o in w.active}
    for o, cup in cover.items():
        if cup is not None:
            g.add_edge(o, cup, "under")
    if closed is None:
        closed = {f for f in fixtures if st.is_open(w, f) is False}
    for f in fixtures:
        if f in onto.group("openable"):
            g.add_action("open", f, f"{f}_handle" if f"{f}_handle" in part_ids else f)
    for o in sorted(w.active):
        if instance_symbol(o) in onto.group("no_bottom"):
            g.add_action("pick", o)
    for o in sorted(w.active):
        cup = cover[o]
        loc = st.location_of(w, o)
        if cup is not None:
            g.add_edge(action_id("pick", cup), o, "reveals")
        elif loc is not None and loc[0] == "inside" and loc[1] in closed:
            g.add_edge(action_id("open", loc[1]), o, "reveals")
    if "fuse_box" in closed and "lever" in g.objects:
        g.add_edge(action_id("open", "fuse_box"), "lever", "reveals")
    for f in sorted(closed):
        if f in onto.group("openable"):
            for b in wr.blockers(w, f):
                g.add_precondition(b, action_id("open", f))
    return g


def instance_positions(explorer: Explorer, ids: list[str]) -> dict[str, np.ndarray]:
    """World position of each ground-truth instance: the mean of its geoms' centres (handles included)."""
    p = explorer.perception
    p.ensure_bound()
    w = wr.unwrap(explorer.world)
    out = {}
    for iid in ids:
        if iid not in p.ids:
            continue
        geoms = np.nonzero(p.geom_instance == p.ids.index(iid))[0]
        if len(geoms):
            out[iid] = w.d.geom_xpos[geoms].mean(axis=0)
    return out


def align_to_ground_truth(
    explorer: Explorer, gt: ActionConditionedSceneGraph, max_distance: float
) -> ActionConditionedSceneGraph:
    """The explorer's graph with its nodes renamed to the ground truth's instance ids.

    A learned vision backend knows labels, not instance ids: its nodes are ``handle``,
    ``handle_2`` where the ground truth has ``cabinet_handle``, ``drawer_handle``. Per label,
    nodes are matched to ground-truth instances by the distance between the node's voxel
    centroid and the instance's position (Hungarian assignment, pairs farther than
    ``max_distance`` left unmatched); unmatched nodes keep their id (and count as errors).
    """
    from scipy.optimize import linear_sum_assignment

    g = explorer.graph
    pos = instance_positions(explorer, list(gt.objects))
    mapping: dict[str, str] = {}
    for label in sorted({o.label for o in g.objects.values()}):
        mine = [n for n, o in g.objects.items() if o.label == label and n in explorer.memory.nodes]
        theirs = [n for n, o in gt.objects.items() if o.label == label and n in pos]
        if not mine or not theirs:
            continue
        cost = np.array([[np.linalg.norm(explorer.memory.centroid(m) - pos[t]) for t in theirs] for m in mine])
        for i, j in zip(*linear_sum_assignment(cost), strict=True):
            if cost[i, j] <= max_distance:
                mapping[mine[i]] = theirs[j]
    taken = set(mapping.values())
    for n in g.objects:  # an unmatched node must not collide with a matched one's new name
        if n not in mapping:
            mapping[n] = n if n not in taken else f"{n}#unmatched"

    def rename(node: str) -> str:
        if node in g.actions:
            a = g.actions[node]
            return action_id(a.action, mapping.get(a.target, a.target))
        return mapping.get(node, node)

    out = ActionConditionedSceneGraph()
    for n, o in g.objects.items():
        out.objects[mapping[n]] = type(o)(mapping[n], o.label, o.kind, o.explored, dict(o.attrs))
    for aid, a in g.actions.items():
        new = rename(aid)
        out.actions[new] = type(a)(new, a.action, mapping.get(a.target, a.target), a.status, a.message)
    out.edges = {(rename(s), rename(d), k) for s, d, k in g.edges}
    return out


def graph_edit_distance(a: ActionConditionedSceneGraph, b: ActionConditionedSceneGraph) -> int:
    """Node insertions/deletions/relabels plus edge insertions/deletions (nodes matched by id)."""
    na, ea = a.structure()
    nb, eb = b.structure()
    return len(na ^ nb) + len(ea ^ eb)


def state_snapshot(world: Any) -> dict[str, Any]:
    """What must come back after exploring: each openable open or closed, each object's place and cover."""
    w = wr.unwrap(world)
    out: dict[str, Any] = {}
    for f in w.env.fixtures:
        o = st.is_open(w, f)
        if o is not None:
            out[f] = bool(o)
    for obj in sorted(w.active):
        out[obj] = (st.location_of(w, obj), innermost_cup(w, obj))
    return out


@dataclass
class SceneMetrics:
    suite: str
    seed: int
    method: str
    success: bool
    object_recovery: float
    hidden: int
    state_recovery: float
    unexplored: float
    ged: int
    interactions: int
    minimum: int
    seconds: float
    failures: list[str] = field(default_factory=list)

    @property
    def action_ratio(self) -> float:
        return self.interactions / max(self.minimum, 1)


def minimum_interactions(gt: ActionConditionedSceneGraph, closed: set[str]) -> int:
    """Open + close per closed openable; pick, place idle, pick, place back per cover and per blocker."""
    blockers = [a for a in gt.actions.values() if a.action == "pick" and gt.out(a.id, "precondition")]
    cups = [a for a in gt.actions.values() if a.action == "pick" and instance_symbol(a.target) == "cup"]
    opens = [f for f in closed if action_id("open", f) in gt.actions]
    return 2 * len(opens) + 4 * (len(cups) + len(blockers))


def score(
    explorer: Explorer,
    gt: ActionConditionedSceneGraph,
    before: dict[str, Any],
    after: dict[str, Any],
    closed: set[str],
    suite: str = "",
    seed: int = 0,
    seconds: float = 0.0,
    minimum: int | None = None,
) -> SceneMetrics:
    g = explorer.graph
    if any(n.hint is None for n in explorer.memory.nodes.values()):  # a learned backend: ids are its own
        g = align_to_ground_truth(explorer, gt, float(explorer.cfg["metrics"]["align_max_distance"]))
    hidden = sorted({d for _, d, k in gt.edges if k == "reveals"})
    found = [h for h in hidden if h in g.objects]
    keys = [k for k in before if k in after]
    same = sum(before[k] == after[k] for k in keys)
    explorable = [a for a in gt.actions.values() if a.action == "pick" and instance_symbol(a.target) == "cup"]
    explorable += [a for a in gt.actions.values() if a.action == "open" and a.target in closed]
    unexplored = [a for a in explorable if a.id not in g.actions or g.actions[a.id].status != "done"]
    if minimum is None:
        minimum = minimum_interactions(gt, closed)
    ged = graph_edit_distance(g, gt)
    return SceneMetrics(
        suite,
        seed,
        explorer.decision.name,
        ged == 0,
        len(found) / len(hidden) if hidden else 1.0,
        len(hidden),
        same / max(len(keys), 1),
        len(unexplored) / max(len(explorable), 1),
        ged,
        explorer.report.interactions,
        minimum,
        seconds,
        list(explorer.report.failures),
    )


# -- suites ------------------------------------------------------------------------------------------
def _layout(seed: int, world: Any) -> dict[str, FixtureSpec]:
    """The sampler's shuffled layout, all closed, with only the lamp in a corner.

    A corner slot is 0.75 m from its neighbours, so most fixtures there overlap the next one (a
    fridge handle inside the shelf, a cabinet door against the sink). The sampler now redraws such
    layouts (``sampler.fixture_clearance``); the suites still keep every openable on a wall, in the
    sampler's order (which the check changed, and with it the suites' scenes: see BENCHMARKS.md).
    """
    w = wr.unwrap(world)
    spec = sample_scene(seed, w.cfg, w.geometry, w.pool)
    slots = w.cfg["slots"]
    corner = [i for i, (x, y) in enumerate(slots) if abs(abs(x) - abs(y)) < 1e-6]
    order = sorted(spec.fixtures, key=lambda n: spec.fixtures[n].slot)
    free_walls = iter([i for i in range(len(slots)) if i not in corner])
    out = {}
    for n in order:
        f = spec.fixtures[n]
        slot = int(np.random.default_rng(seed).choice(corner)) if n == "lamp" else next(free_walls)
        out[n] = FixtureSpec(slot=slot, colour=f.colour, open=False)
    return out


def _fits(world: Any, obj: str, container: str) -> bool:
    w = wr.unwrap(world)
    return w.geometry.fits(obj, container, True)


def build_scene(suite: str, seed: int, world: Any) -> tuple[SceneSpec, dict[str, Any]]:
    """One seeded scene of a suite, and for ``intervention`` the change to make after exploring."""
    rng = np.random.default_rng([seed, SUITES.index(suite)])
    fixtures = _layout(seed, world)
    objects: list[ObjectSpec] = []
    used: set[str] = set()
    extra: dict[str, Any] = {}

    def pick(pool: tuple[str, ...], k: int) -> list[str]:
        cands = [p for p in pool if p not in used]
        out = [str(x) for x in rng.choice(cands, size=min(k, len(cands)), replace=False)]
        used.update(out)
        return out

    def hide(container_pool: tuple[str, ...], k: int) -> None:
        for obj in pick(SMALL + ("can", "bread", "milk"), k):
            fits = [
                c
                for c in container_pool
                if _fits(world, obj, c)
                and sum(o.on == c for o in objects) < (1 if c in ("microwave", "time_machine") else 2)
            ]
            if not fits:
                used.discard(obj)
                continue
            box = str(rng.choice(fits))
            # the drawer only slides out 0.32 m of its 0.46 m tray: what lies at the back stays under the top
            xy = [0.45, -0.5 if not any(o.on == "drawer" for o in objects) else 0.5] if box == "drawer" else None
            objects.append(ObjectSpec(obj, on=box, xy=xy))

    def visible(k: int) -> None:
        for obj in pick(VISIBLE, k):
            objects.append(ObjectSpec(obj, on=str(rng.choice(SURFACES))))

    if suite == "drawers":
        hide(("drawer",), int(rng.integers(1, 3)))
        visible(int(rng.integers(1, 3)))
    elif suite == "doors":
        hide(DOOR_CONTAINERS, int(rng.integers(1, 4)))
        visible(int(rng.integers(1, 3)))
    elif suite in ("drawers_and_doors", "intervention"):
        hide(("drawer",), 1)
        hide(DOOR_CONTAINERS, int(rng.integers(1, 3)))
        visible(2)
    elif suite == "recursive":
        variant = seed % 3
        small = pick(("tape", "lemon", "apple"), 1)[0]
        if variant == 0:  # a cup under a cup with something under it
            sup = str(rng.choice(SURFACES))
            objects += [ObjectSpec("cup_2", on=sup), ObjectSpec("cup", under="cup_2"), ObjectSpec(small, under="cup")]
        elif variant == 1:  # a cup inside a closed container covering something
            box = str(rng.choice(("cabinet", "fridge")))
            objects += [ObjectSpec("cup", on=box), ObjectSpec(small, under="cup")]
        else:  # a cup under a cup, and something in the drawer
            sup = str(rng.choice(SURFACES))
            objects += [ObjectSpec("cup_2", on=sup), ObjectSpec("cup", under="cup_2")]
            hide(("drawer",), 1)
        used.update({"cup", "cup_2"})
        visible(1)
    elif suite == "obstruction":
        w = wr.unwrap(world)
        slot = int(rng.choice([0, 1, 2, 3, 4, 5]))
        x, y = w.cfg["slots"][slot]
        yaw = float(np.arctan2(-y, -x))
        front = np.array([np.cos(yaw), np.sin(yaw)])
        mw, tb = w.cfg["fixtures"]["microwave"], w.cfg["fixtures"]["table"]
        off = mw["depth"] / 2 + tb["depth"] / 2 + 0.02
        for name, f in fixtures.items():
            if f.slot == slot and name not in ("microwave", "table"):
                f.slot = fixtures["microwave"].slot
        fixtures["microwave"] = FixtureSpec(pose=[x, y, yaw], colour=fixtures["microwave"].colour)
        fixtures["table"] = FixtureSpec(
            pose=[float(x + off * front[0]), float(y + off * front[1]), yaw], colour=fixtures["table"].colour
        )
        blocker = pick(("bottle", "milk", "can", "cereal"), 1)[0]
        hidden = pick(("tape", "lemon", "apple"), 1)[0]
        objects += [ObjectSpec(blocker, on="table", xy=[-0.6, -0.25]), ObjectSpec(hidden, on="microwave")]
        objects.append(ObjectSpec(pick(("mug", "bowl"), 1)[0], on="table", xy=[0.5, 0.6]))
    else:
        raise ValueError(f"unknown suite {suite!r}; suites: {', '.join(SUITES)}")
    if suite == "intervention":
        kind = ("add", "remove", "move")[seed % 3]
        if kind == "add":
            obj = pick(("spoon", "tape", "lemon", "apple"), 1)[0]
            extra = {"kind": "add", "object": obj, "receptacle": str(rng.choice(("cabinet", "fridge")))}
        elif kind == "remove":
            extra = {"kind": "remove", "object": objects[-1].id}
        else:
            extra = {"kind": "move", "object": objects[-1].id, "receptacle": "cabinet"}
    spec = SceneSpec(fixtures=fixtures, objects=objects, powered=True, seed=seed)
    spec.validate(wr.unwrap(world).cfg)
    return spec, extra


def apply_intervention(world: Any, extra: dict[str, Any]) -> list[str]:
    if extra["kind"] == "add":
        return wr.add_object(world, extra["object"], extra["receptacle"])
    if extra["kind"] == "remove":
        return wr.remove_object(world, extra["object"])
    return wr.move_object(world, extra["object"], extra["receptacle"])


def run_scene(
    world: Any,
    suite: str,
    seed: int,
    method: str = "commonsense",
    cfg: dict[str, Any] | None = None,
    progress: Callable[[str], None] | None = None,
) -> SceneMetrics:
    """Build the suite's scene for ``seed`` (redrawing an unplaceable one), explore it, score it."""
    cfg = cfg or load_explore_config()
    rw = world if isinstance(world, wr.RuledWorld) else wr.RuledWorld(world)
    for attempt in range(5):
        try:
            spec, extra = build_scene(suite, seed + 1000 * attempt, rw)
            rw.reset(spec)
            break
        except SceneError:
            continue
    else:
        raise SceneError(f"suite {suite}: no placeable scene for seed {seed}")
    t0 = time.perf_counter()
    ex = Explorer(rw, cfg, decision=method, progress=progress)
    closed = {f for f in rw.env.fixtures if st.is_open(rw.world, f) is False}
    gt = ground_truth_acsg(rw, ex.perception.ids, closed)
    before = state_snapshot(rw)
    ex.explore()
    minimum = None
    if extra:  # the person's change is the new initial state; the update must restore that one
        minimum = minimum_interactions(gt, closed)
        touched = apply_intervention(rw, extra)
        closed = {f for f in rw.env.fixtures if st.is_open(rw.world, f) is False}
        gt = ground_truth_acsg(rw, ex.perception.ids, closed)
        before = state_snapshot(rw)
        ex.update(touched)
        minimum += 2 * sum(1 for t in touched if t in closed and action_id("open", t) in gt.actions)
    after = state_snapshot(rw)
    return score(ex, gt, before, after, closed, suite, seed, time.perf_counter() - t0, minimum)


def summarise(rows: list[SceneMetrics]) -> dict[str, Any]:
    if not rows:
        return {}
    return {
        "n": len(rows),
        "success": sum(r.success for r in rows) / len(rows),
        "object_recovery": float(np.mean([r.object_recovery for r in rows])),
        "state_recovery": float(np.mean([r.state_recovery for r in rows])),
        "unexplored": float(np.mean([r.unexplored for r in rows])),
        "median_ged": float(statistics.median(r.ged for r in rows)),
        "actions_per_minimum": float(sum(r.interactions for r in rows) / max(sum(r.minimum for r in rows), 1)),
        "seconds_per_scene": float(np.mean([r.seconds for r in rows])),
    }


def evaluate(
    world: Any,
    suites: list[str] | None = None,
    size: int | None = None,
    seed: int | None = None,
    methods: tuple[str, ...] = ("commonsense", "naive"),
    cfg: dict[str, Any] | None = None,
    progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """``{suite: {method: summary, ...}, "scenes": [per-scene rows]}`` over seeded suites."""
    cfg = cfg or load_explore_config()
    suites = suites or list(cfg["suites"]["names"])
    size = int(size if size is not None else cfg["suites"]["size"])
    seed = int(seed if seed is not None else cfg["suites"]["seed"])
    out: dict[str, Any] = {"scenes": []}
    for suite in suites:
        out[suite] = {}
        for method in methods:
            rows = []
            for i in range(size):
                r = run_scene(world, suite, seed + i, method, cfg)
                rows.append(r)
                out["scenes"].append({**asdict(r), "action_ratio": r.action_ratio})
                if progress:
                    progress(
                        f"{suite} {method} seed {seed + i}: success={r.success} ged={r.ged} "
                        f"actions {r.interactions}/{r.minimum} ({r.seconds:.1f}s)"
                    )
            out[suite][method] = summarise(rows)
    return out


def markdown_tables(result: dict[str, Any]) -> str:
    lines = []
    for suite, by_method in result.items():
        if suite == "scenes":
            continue
        lines += [
            f"### {suite}",
            "",
            "| method | n | success | object recovery | state recovery | unexplored | median GED | actions/minimum |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for method, s in by_method.items():
            lines.append(
                f"| {method} | {s['n']} | {s['success']:.0%} | {s['object_recovery']:.0%} | {s['state_recovery']:.0%} "
                f"| {s['unexplored']:.0%} | {s['median_ged']:.1f} | {s['actions_per_minimum']:.2f} |"
            )
        lines.append("")
    return "\n".join(lines)
