"""The action-conditioned scene graph (ACSG) of RoboEXP.

Nodes are objects (fixtures, movables, and parts such as handles and buttons) and actions
(``open`` a door/drawer, ``pick`` an object away). Edges, each with a type:

- object -> action ``affords``: the handle (or fixture) that is opened, the cup that is lifted;
- action -> object ``reveals``: what the action uncovered;
- object -> object spatial relations ``on`` / ``inside`` / ``under`` (Algorithm 1) and
  ``belongs_to`` (part -> fixture), from geometric heuristics over the memory;
- action -> action ``precondition`` (Algorithm 2): moving an obstructing object away must
  happen before the door can open.

The graph serialises to JSON (:meth:`to_dict` / :meth:`from_dict`), renders to PNG
(:meth:`render_png`), and answers existence queries and retrieval paths.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from runtime.explore.memory import oriented_footprint
from sim.files import atomic_write_text

if TYPE_CHECKING:  # pragma: no cover
    from runtime.explore.memory import VoxelMap

SPATIAL = ("on", "inside", "under", "belongs_to")
EDGE_TYPES = ("affords", "reveals", "precondition", *SPATIAL)
CONTAINERS = ("cabinet", "drawer", "microwave", "fridge", "time_machine", "fuse_box")
BOWLS = ("bowl",)
PLATES = ("plate",)


@dataclass
class ObjectNode:
    id: str
    label: str
    kind: str  # fixture | part | movable
    explored: bool = False
    attrs: dict[str, Any] = field(default_factory=dict)


@dataclass
class ActionNode:
    id: str  # "open:cabinet", "pick:cup_2"
    action: str  # open | pick
    target: str  # the object node it acts on (the fixture for open, the object for pick)
    status: str = "pending"  # pending | done | failed | skipped
    message: str = ""


Edge = tuple[str, str, str]  # (src, dst, type)


def action_id(action: str, target: str) -> str:
    return f"{action}:{target}"


class ActionConditionedSceneGraph:
    def __init__(self) -> None:
        self.objects: dict[str, ObjectNode] = {}
        self.actions: dict[str, ActionNode] = {}
        self.edges: set[Edge] = set()

    # -- building --------------------------------------------------------------------------------
    def add_object(self, node_id: str, label: str, kind: str, **attrs: Any) -> ObjectNode:
        if node_id not in self.objects:
            self.objects[node_id] = ObjectNode(node_id, label, kind, attrs=dict(attrs))
        return self.objects[node_id]

    def remove_object(self, node_id: str) -> None:
        """Drop an object and every edge touching it; actions on it go too."""
        self.objects.pop(node_id, None)
        for aid in [a for a, n in self.actions.items() if n.target == node_id]:
            self.remove_action(aid)
        self.edges = {e for e in self.edges if node_id not in (e[0], e[1])}

    def add_action(self, action: str, target: str, source: str | None = None) -> ActionNode:
        """An action node on ``target``, with the ``affords`` edge from ``source`` (default the target)."""
        aid = action_id(action, target)
        if aid not in self.actions:
            self.actions[aid] = ActionNode(aid, action, target)
        self.edges.add((source or target, aid, "affords"))
        return self.actions[aid]

    def remove_action(self, aid: str) -> None:
        self.actions.pop(aid, None)
        self.edges = {e for e in self.edges if aid not in (e[0], e[1])}

    def add_edge(self, src: str, dst: str, kind: str) -> None:
        assert kind in EDGE_TYPES, kind
        self.edges.add((src, dst, kind))

    def remove_edges(self, node: str, kinds: tuple[str, ...], outgoing: bool = True) -> None:
        self.edges = {e for e in self.edges if not (e[2] in kinds and e[0 if outgoing else 1] == node)}

    def add_precondition(self, blocker: str, blocked_action: str) -> ActionNode:
        """Algorithm 2: ``blocker`` obstructs ``blocked_action``: add ``pick:blocker`` before it."""
        a = self.add_action("pick", blocker)
        self.add_edge(a.id, blocked_action, "precondition")
        return a

    # -- queries -----------------------------------------------------------------------------------
    def out(self, node: str, kind: str | None = None) -> list[str]:
        return sorted(d for s, d, k in self.edges if s == node and (kind is None or k == kind))

    def into(self, node: str, kind: str | None = None) -> list[str]:
        return sorted(s for s, d, k in self.edges if d == node and (kind is None or k == kind))

    def find(self, label_or_id: str) -> list[str]:
        """Object nodes with this id or label (existence query)."""
        return sorted(n for n, o in self.objects.items() if label_or_id in (n, o.label))

    def exists(self, label_or_id: str) -> bool:
        return bool(self.find(label_or_id))

    def support_of(self, node: str) -> tuple[str, str] | None:
        for rel in ("on", "inside"):
            dst = self.out(node, rel)
            if dst:
                return rel, dst[0]
        return None

    def retrieval_actions(self, target: str) -> list[str]:
        """Action nodes from the root to ``target`` in topological order (preconditions first)."""
        chain: list[str] = []
        node = target
        seen: set[str] = set()
        while node not in seen:
            seen.add(node)
            revealing = self.into(node, "reveals")
            if not revealing:
                break
            aid = revealing[0]
            chain.append(aid)
            src = self.into(aid, "affords")
            node = self.actions[aid].target if not src else src[0]
            parent = self.out(node, "belongs_to")
            if parent:
                node = parent[0]
        ordered: list[str] = []

        def visit(aid: str) -> None:
            for pre in self.into(aid, "precondition"):
                if pre not in ordered:
                    visit(pre)
            if aid not in ordered:
                ordered.append(aid)

        for aid in reversed(chain):
            visit(aid)
        return ordered

    # -- io ----------------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        return {
            "objects": [asdict(o) for o in sorted(self.objects.values(), key=lambda o: o.id)],
            "actions": [asdict(a) for a in sorted(self.actions.values(), key=lambda a: a.id)],
            "edges": [list(e) for e in sorted(self.edges)],
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> ActionConditionedSceneGraph:
        g = cls()
        for o in data.get("objects", []):
            g.objects[o["id"]] = ObjectNode(**o)
        for a in data.get("actions", []):
            g.actions[a["id"]] = ActionNode(**a)
        for s, d, k in data.get("edges", []):
            if k not in EDGE_TYPES:
                raise ValueError(f"unknown edge type {k!r} in ACSG edge {s} -> {d}")
            g.edges.add((s, d, k))
        return g

    def save(self, path: str | Path) -> Path:
        return atomic_write_text(path, json.dumps(self.to_dict(), indent=2) + "\n")

    @classmethod
    def load(cls, path: str | Path) -> ActionConditionedSceneGraph:
        return cls.from_dict(json.loads(Path(path).read_text()))

    def structure(self) -> tuple[frozenset, frozenset]:
        """What equality to the ground truth compares: labelled nodes and typed edges."""
        nodes = frozenset(
            [("object", o.id, o.label) for o in self.objects.values()]
            + [("action", a.id, a.action) for a in self.actions.values()]
        )
        return nodes, frozenset(self.edges)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, ActionConditionedSceneGraph) and self.structure() == other.structure()

    __hash__ = None  # type: ignore[assignment]

    # -- rendering -----------------------------------------------------------------------------------
    def render_png(self, path: str | Path, dpi: int = 110, title: str = "") -> Path:
        """Draw the graph: objects as boxes (fixtures grey, parts light, movables blue), actions as ellipses."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        pos = self._layout()
        fig_w = max(8.0, 1.3 * max((p[0] for p in pos.values()), default=1) + 2)
        fig_h = max(4.0, 1.1 * max((-p[1] for p in pos.values()), default=1) + 2)
        fig, ax = plt.subplots(figsize=(min(fig_w, 40), min(fig_h, 30)))
        colours = {
            "affords": "#2a7",
            "reveals": "#d62",
            "precondition": "#c00",
            "on": "#555",
            "inside": "#337",
            "under": "#a3a",
            "belongs_to": "#999",
        }
        for s, d, k in sorted(self.edges):
            if s not in pos or d not in pos:
                continue
            (x0, y0), (x1, y1) = pos[s], pos[d]
            ax.annotate(
                "",
                xy=(x1, y1),
                xytext=(x0, y0),
                arrowprops=dict(
                    arrowstyle="->",
                    color=colours[k],
                    lw=1.2,
                    linestyle="--" if k in SPATIAL else "-",
                    shrinkA=12,
                    shrinkB=12,
                ),
            )
            ax.text((x0 + x1) / 2, (y0 + y1) / 2, k, fontsize=6, color=colours[k], ha="center")
        fill = {"fixture": "#ddd", "part": "#f4f4f4", "movable": "#cde"}
        for nid, (x, y) in pos.items():
            if nid in self.objects:
                o = self.objects[nid]
                ax.text(
                    x,
                    y,
                    nid,
                    ha="center",
                    va="center",
                    fontsize=7,
                    bbox=dict(boxstyle="round", fc=fill.get(o.kind, "#fff"), ec="#333"),
                )
            else:
                a = self.actions[nid]
                ec = {"done": "#2a7", "failed": "#c00"}.get(a.status, "#888")
                ax.text(
                    x,
                    y,
                    f"{a.action}\n{a.target}",
                    ha="center",
                    va="center",
                    fontsize=6,
                    bbox=dict(boxstyle="ellipse", fc="#ffe", ec=ec),
                )
        xs = [p[0] for p in pos.values()] or [0]
        ys = [p[1] for p in pos.values()] or [0]
        ax.set_xlim(min(xs) - 1, max(xs) + 1)
        ax.set_ylim(min(ys) - 1, max(ys) + 1)
        ax.axis("off")
        if title:
            ax.set_title(title)
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.tmp.png")
        fig.savefig(tmp, dpi=dpi, bbox_inches="tight")
        plt.close(fig)
        tmp.replace(path)
        return path

    def _layout(self) -> dict[str, tuple[float, float]]:
        """Layered layout: fixtures on top, then what hangs below them through relations and actions."""
        children: dict[str, list[str]] = {}
        parent: dict[str, str] = {}
        for s, d, k in sorted(self.edges):
            if k in ("on", "inside", "belongs_to") and s in self.objects and s not in parent and d != s:
                parent[s] = d
            elif k in ("affords", "reveals") and d not in parent:
                parent[d] = s
            elif k == "precondition" and s not in parent:
                parent[s] = d
        for c, p in parent.items():
            children.setdefault(p, []).append(c)
        roots = sorted(n for n in list(self.objects) + list(self.actions) if n not in parent)
        pos: dict[str, tuple[float, float]] = {}
        col = [0.0]

        def place(n: str, depth: int, seen: set[str]) -> float:
            if n in seen:
                return col[0]
            seen.add(n)
            kids = sorted(children.get(n, []))
            if not kids:
                x = col[0]
                col[0] += 1.2
            else:
                xs = [place(k, depth + 1, seen) for k in kids]
                x = float(np.mean(xs))
            pos[n] = (x, -1.4 * depth)
            return x

        seen: set[str] = set()
        for r in roots:
            place(r, 0, seen)
        for n in list(self.objects) + list(self.actions):  # cycles, if any
            if n not in pos:
                place(n, 0, seen)
        return pos


# -- Algorithm 1: spatial relations from memory geometry ------------------------------------------------
def infer_relations(
    graph: ActionConditionedSceneGraph,
    memory: VoxelMap,
    cfg: dict[str, Any],
    changed: set[str] | None = None,
    held: set[str] | None = None,
) -> None:
    """Add/refresh ``on``/``inside``/``under``/``belongs_to`` edges of nodes whose geometry changed.

    A relation is recomputed when either end changed (``changed``; all nodes when None), so a
    covered object that is no longer visible keeps its geometry and gets ``under`` again when
    its cup is put back. Held objects rest on nothing.
    """
    r = cfg["relations"]
    held = held or set()
    ids = [n for n in graph.objects if n in memory.nodes]
    todo = set(ids) if changed is None else {n for n in ids if n in changed}
    if changed is not None:  # a changed support or cup touches the objects related to it
        for n in ids:
            if n not in todo and memory.nodes[n].kind == "movable":
                for s, d, k in graph.edges:
                    if s == n and d in changed and k in SPATIAL:
                        todo.add(n)
                if any(graph.objects[c].label == "cup" for c in changed if c in graph.objects):
                    todo.add(n)
        if any(memory.nodes[c].kind == "fixture" for c in changed if c in memory.nodes):
            todo |= {n for n in ids if memory.nodes[n].kind == "part"}  # a fixture seen later may own a part
    boxes = {n: memory.bbox(n, static_only=True) for n in ids}
    fixtures = [n for n in ids if memory.nodes[n].kind == "fixture"]
    footprints = {  # an open drawer's tray sticks out of the body: its contents are still inside
        f: oriented_footprint(memory.points(f), memory.size) if memory.nodes[f].articulated else memory.footprint(f)
        for f in fixtures
    }
    movables = [n for n in ids if memory.nodes[n].kind == "movable"]
    for n in sorted(todo):
        kind = memory.nodes[n].kind
        lo, hi = boxes[n]
        if kind == "part":  # a part belongs to the fixture its voxels touch (nearest point, not bounding boxes)
            graph.remove_edges(n, ("belongs_to",))
            pp = memory.points(n)
            cands = []
            for f in fixtures:
                fpts = memory.points(f)
                near = fpts[np.all(np.abs(fpts - pp.mean(axis=0)) <= 0.5, axis=1)]
                if len(near) == 0:
                    continue
                gap = float(np.sqrt(((near[:, None, :] - pp[None, :, :]) ** 2).sum(-1)).min())
                if gap <= float(r["part_distance"]):
                    # commonsense tie-break where fixtures touch: a handle belongs to something that opens
                    opens = graph.objects[n].label != "handle" or graph.objects[f].label in CONTAINERS
                    cands.append((not opens, gap, f))
            if cands:
                graph.add_edge(n, min(cands)[2], "belongs_to")
            continue
        if kind != "movable":
            continue
        graph.remove_edges(n, ("on", "inside", "under"))
        if n in held:
            continue
        c = (lo + hi) / 2
        # covered by a cup: the footprint inside the cup's, below its top
        covers = []
        for cup in movables:
            if cup == n or graph.objects[cup].label != "cup" or cup in held:
                continue
            clo, chi = boxes[cup]
            m = float(r["under_margin"])
            if (
                np.all(lo[:2] >= clo[:2] - m)
                and np.all(hi[:2] <= chi[:2] + m)
                and hi[2] <= chi[2] + memory.size / 2  # strictly below the cover's top (to a voxel)
                and lo[2] >= clo[2] - 0.03
                and (hi[2] < chi[2] or (hi - lo)[:2].prod() < (chi - clo)[:2].prod())
            ):
                covers.append((float((chi - clo)[:2].prod()), cup))
        if covers:  # nested cups: the innermost one covers it
            graph.add_edge(n, min(covers)[1], "under")
        # supported by a plate/bowl, else on/in a fixture
        support: tuple[str, str] | None = None
        gap = float(r["support_gap"])
        for s in movables:
            lab = graph.objects[s].label
            if s == n or s in held or lab not in BOWLS + PLATES:
                continue
            slo, shi = boxes[s]
            if np.all(c[:2] >= slo[:2]) and np.all(c[:2] <= shi[:2]) and slo[2] - 0.01 <= lo[2] <= shi[2] + gap:
                support = ("inside" if lab in BOWLS else "on", s)
                break
        if support is None:
            best_top, tightest = -1e9, np.inf
            m = float(r["inside_margin"])
            for f in fixtures:
                fp = footprints[f]
                lab = graph.objects[f].label
                inside_xy = bool(fp.contains_xy(c, m if lab in CONTAINERS else 0.0)[0])
                if not inside_xy:
                    continue
                if lab in CONTAINERS:
                    # where footprints overlap, the smallest box holding it is the one it is in
                    area = float(fp.half.prod())
                    if fp.z[0] + m <= c[2] <= fp.z[1] - m and area < tightest:
                        tightest, support = area, ("inside", f)
                    continue
                if tightest == np.inf and fp.z[0] - 0.01 <= lo[2] <= fp.z[1] + gap and fp.z[1] > best_top:
                    best_top, support = fp.z[1], ("on", f)
        if support is not None:
            graph.add_edge(n, support[1], support[0])
