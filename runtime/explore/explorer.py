"""The RoboEXP loop: perceive, remember, build the ACSG, decide, act (through the action stack).

::

    explorer = Explorer(world)              # world: sim.world.World (or a RuledWorld wrapper)
    report = explorer.explore()             # scan, then explore depth first, restoring as it goes
    explorer.graph.exists("tape")           # object existence
    explorer.retrieval_plan("tape")         # [("goto", "bottle"), ("pickup", "bottle"), ...]
    touched = world_rules.add_object(world, "spoon", "drawer")   # a change made by a person
    explorer.update(touched)                # re-explore what changed; the graph is updated, not rebuilt
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from runtime.explore import world_rules as wr
from runtime.explore.acsg import ActionConditionedSceneGraph, action_id, infer_relations
from runtime.explore.action_stack import ActionModule, ActionStack, StackEntry
from runtime.explore.decision import DecisionModule, fixture_frame, handle_of, make_decision
from runtime.explore.memory import VoxelMap
from runtime.explore.perception import InstanceCloud, Perception, View, VisionBackend
from sim import state as st
from sim.objects import instance_symbol
from sim.ontology import default_ontology

DEFAULT_CONFIG = Path(__file__).resolve().parents[2] / "conf" / "explore" / "default.yaml"
PART_LABELS = ("handle", "button", "lever")


@functools.lru_cache(maxsize=4)
def _read(path: str) -> str:
    return Path(path).read_text()


def load_explore_config(path: str | Path | None = None, overrides: dict[str, Any] | None = None) -> dict[str, Any]:
    """``conf/explore/default.yaml`` as a fresh dict, with nested ``overrides`` merged in."""
    cfg = yaml.safe_load(_read(str(path or DEFAULT_CONFIG)))

    def merge(a: dict, b: dict) -> None:
        for k, v in b.items():
            if isinstance(v, dict) and isinstance(a.get(k), dict):
                merge(a[k], v)
            else:
                a[k] = v

    merge(cfg, overrides or {})
    return cfg


class ExplorationError(RuntimeError):
    """A query the graph cannot answer (a target that does not exist); the message says why."""


@dataclass
class ExplorationReport:
    interactions: int = 0  # open, close, pickup, place executed (goto is navigation)
    popped: int = 0
    found: list[str] = field(default_factory=list)  # objects revealed by an action
    failures: list[str] = field(default_factory=list)  # what it could not do, one line each
    notes: list[str] = field(default_factory=list)

    def summary(self) -> str:
        parts = [f"{self.interactions} interactions", f"found {len(self.found)} hidden: {', '.join(self.found) or '-'}"]
        if self.failures:
            parts.append("could not: " + "; ".join(self.failures))
        parts += self.notes
        return " | ".join(parts)


class Explorer:
    def __init__(
        self,
        world: Any,
        cfg: dict[str, Any] | None = None,
        decision: DecisionModule | str | None = None,
        backend: VisionBackend | None = None,
        progress: Callable[[str], None] | None = None,
        record_frames: bool = False,
    ):
        self.world = world if isinstance(world, wr.RuledWorld) else wr.RuledWorld(world)
        world = self.world
        self.cfg = cfg or load_explore_config()
        self.onto = default_ontology()
        self.perception = Perception(wr.unwrap(world), self.cfg, backend)
        self.memory = VoxelMap(self.cfg, self._kind_of)
        self.graph = ActionConditionedSceneGraph()
        self.decision = (
            decision if decision is not None and not isinstance(decision, str) else make_decision(self.cfg, decision)
        )
        self.stack = ActionStack()
        self.actions = ActionModule(world, self.cfg)
        self.actions.resolve = self._world_target
        self._targets: dict[str, str] = {}  # learned node -> the world instance it was resolved to
        self._moved_twins: dict[str, list[str]] = {}  # lifted node -> its twins, moved with it
        self.report = ExplorationReport()
        self.progress = progress or (lambda _msg: None)
        self.frames: list[tuple[str, np.ndarray]] | None = [] if record_frames else None
        self._rel_step = 0
        self._handle_closed: dict[str, np.ndarray] = {}
        self._frames: dict[str, Any] = {}  # fixture frames estimated while closed
        self._initially_open: set[str] = set()

    def _kind_of(self, label: str) -> str:
        if label in PART_LABELS:
            return "part"
        return "fixture" if label in self.onto.kinds["fixture"] else "movable"

    def _world_target(self, node: str) -> str:
        """What the world is asked to act on for a graph node.

        Fixture names are the floor plan's, and an oracle node is the world's instance id (its
        track hint). A learned node names itself (its ``plate_3`` need not exist in the world), so
        the robot points at where it saw it and the world resolves the movable object there, the
        one nearest the node's centroid within ``actions.resolve_radius_m``: the Arena's way of
        resolving a mask to the instance under it, with a 3-D point for the mask. Resolved once per
        node, so the object a node was lifted as is the one put back. A learned movable node with no
        object where it was seen is acted on as nothing (KeyError): its id handed to the world would
        be resolved by name to the world's own instance of that id, wherever that stands.
        """
        obj = self.world_object(node)
        if obj is not None:
            return obj
        n = self.memory.nodes.get(node)
        if n is not None and n.hint is None and n.kind == "movable":
            raise KeyError(f"no object where the {node} was seen")
        return node

    def _visible_movables(self) -> list[str]:
        """The world's movables the camera can have seen: not held, not under a cup, not inside a shut
        box (the cup in the closed fridge is not the bowl seen in front of it, find_hidden-016)."""
        w = wr.unwrap(self.world)

        def visible(o: str) -> bool:
            loc = st.location_of(w, o)
            shut = loc is not None and loc[1] in w.env.fixtures and st.is_open(w, loc[1]) is False
            return o != w.held and w.is_accessible(o) and not shut

        return [o for o in w.active if visible(o)]

    def _object_at(self, node: str, among: list[str] | None = None) -> str | None:
        """The movable of ``among`` (default ``_visible_movables``) nearest a learned movable node's
        centroid, within ``resolve_radius_m``."""
        n = self.memory.nodes.get(node)
        if n is None or n.hint is not None or n.kind != "movable" or not len(n.keys()):
            return None
        w = wr.unwrap(self.world)
        c = self.memory.centroid(node)
        objs = self._visible_movables() if among is None else among
        near = {o: float(np.linalg.norm(st.object_pos(w, o) - c)) for o in objs}
        best = min(near, key=near.get, default=None)
        if best is None or near[best] > float(self.cfg["actions"].get("resolve_radius_m", 0.15)):
            return None
        return best

    def _twins(self, node: str) -> list[str]:
        """Other learned nodes of the object ``node`` acts on (a mug also seen as ``cup_3``): they move
        with it, so the look at the emptied spot does not carve them away as gone."""
        if self.tracks_instances:
            return []
        target = self.world_object(node)
        if target is None:  # not resolved to any object: nothing will move
            return []
        seen = self._visible_movables()  # once for every node, not per node
        return [n for n in self.memory.nodes if n != node and self._object_at(n, seen) == target]

    # -- perception -> memory -> graph ---------------------------------------------------------------
    def perceive(self, views: list[View]) -> list[str]:
        """Fuse views into memory, mirror node changes into the graph, refresh relations; new node ids."""
        added: list[str] = []
        for view in views:
            if self.frames is not None:
                self.frames.append((view.name, view.rgb))
            ch = self.memory.integrate(view, self._on_floor_plan(self.perception.lift(view)))
            for nid in ch["added"]:
                n = self.memory.nodes[nid]
                self.graph.add_object(nid, n.label, n.kind)
                added.append(nid)
            for nid in ch["removed"]:
                if nid in self.graph.objects:
                    self.graph.remove_object(nid)
                    self.progress(f"  {nid} is gone")
                added = [a for a in added if a != nid]
        for nid, node in self.memory.nodes.items():  # what perception saw, for readers of the ACSG JSON
            if nid in self.graph.objects and node.colour_name is not None:
                self.graph.objects[nid].attrs["colour"] = node.colour_name
        changed = {n for n, node in self.memory.nodes.items() if node.changed > self._rel_step}
        infer_relations(self.graph, self.memory, self.cfg, changed)
        self._rel_step = self.memory.step
        return added

    def _on_floor_plan(self, clouds: list[InstanceCloud]) -> list[InstanceCloud]:
        """A learned fixture mask's points where the floor plan has that fixture (a kitchen has one of
        each, so every mask of the label fuses into one node): within ``memory.plan_slack`` times the
        footprint's radius of its centre, ``memory.plan_slack_open`` while it is open (a swung door).
        A "cabinet" mask on the microwave across the room is a misdetection; fused, it stretched the
        cabinet over the whole room and everything seen anywhere was "inside the cabinet"."""
        plan = wr.unwrap(self.world).fixture_map()
        m = self.cfg["memory"]
        out = []
        for c in clouds:
            if c.hint is not None or c.label not in plan or self.memory.kind_of(c.label) != "fixture":
                out.append(c)
                continue
            x, y, r = plan[c.label]
            node = self.memory.nodes.get(c.label)
            slack = float(m.get("plan_slack_open" if node is not None and node.articulated else "plan_slack", 1.5))
            keep = np.hypot(c.points[:, 0] - x, c.points[:, 1] - y) <= slack * r + self.memory.size
            if keep.all():
                out.append(c)
            elif keep.any():
                out.append(dataclasses.replace(c, points=c.points[keep]))
        return out

    def scan(self) -> list[str]:
        """Look at the scene from every static viewpoint (one in front of each fixture)."""
        added: list[str] = []
        w = wr.unwrap(self.world)
        for i, name in enumerate(w.viewpoints()):
            self.world.execute([("goto", name)])
            added += self.perceive(
                [self.perception.scan_view(f"scan_{name}"), self.perception.front_view(f"front_{name}")]
            )
            self.progress(f"scan {i + 1}/{len(w.env.fixtures)} {name}: {len(self.graph.objects)} objects")
        return sorted(set(added) & set(self.graph.objects))

    def _spot_view(self, pos: np.ndarray, name: str) -> View:
        x, y, _ = wr.unwrap(self.world).base_pose()
        to_base = np.array([x, y]) - pos[:2]
        to_base /= max(float(np.linalg.norm(to_base)), 1e-6)
        c = self.cfg["camera"]
        back, up = float(c["spot_back"]), float(c["spot_above"])
        eye = np.array([pos[0] + back * to_base[0], pos[1] + back * to_base[1], pos[2] + up])
        return self.perception.render_at(self.perception.clamp_to_reach(eye), pos, name)

    def _inspect_view(self, fixture: str) -> View:
        """Look into an opened fixture: in front of the face for a door, from above for a drawer."""
        c = self.cfg["camera"]
        if c.get("inspect_from_map", False) and not self.tracks_instances:
            # learned vision: a fixture frame estimated from its own noisy masks can aim the camera at
            # the fixture beside it; the floor plan knows where the fixture's inside is
            view = self.perception.inside_view(fixture, f"inspect_{fixture}")
            if view is not None:
                return view
        handle = handle_of(fixture, self.graph)
        if handle is None or fixture not in self.memory.nodes:
            return self.perception.scan_view(f"inspect_{fixture}")
        f = fixture_frame(fixture, handle, self.memory)
        n3 = np.array([f.normal[0], f.normal[1], 0.0])
        hz = float(self._handle_closed.get(fixture, f.handle)[2])
        if f.revolute:
            face = np.array([f.centre[0], f.centre[1], hz]) + n3 * f.face
            target = face - n3 * min(f.depth / 2, float(c["inspect_depth"]))
            eye = face + n3 * c["inspect_distance"] + np.array([0, 0, c["inspect_above"]])
        else:
            h = self._handle_closed.get(fixture, f.handle)
            target = h + n3 * c["drawer_look_ahead"] - np.array([0, 0, c["drawer_look_below"]])
            eye = target + n3 * c["drawer_inspect_out"] + np.array([0, 0, c["drawer_inspect_above"]])
        return self.perception.render_at(self.perception.clamp_to_reach(eye), target, f"inspect_{fixture}")

    # -- decisions ---------------------------------------------------------------------------------------
    def propose(self, nodes: list[str]) -> None:
        for nid in sorted(nodes, reverse=True):  # reverse: the stack pops them in name order
            node = self.graph.objects.get(nid)
            if node is None or node.explored:
                continue
            node.explored = True
            p = self.decision.propose(nid, self.graph, self.memory)
            if p.skill == "none":
                continue
            a = self.graph.add_action(p.skill, p.target, p.source)
            if a.status == "done" or self.stack.pending("explore", p.skill, p.target):
                continue
            self.stack.push(StackEntry("explore", p.skill, p.target, p.source))

    # -- the loop ------------------------------------------------------------------------------------------
    def explore(self) -> ExplorationReport:
        w = wr.unwrap(self.world)
        self._initially_open = {f for f in w.env.fixtures if st.is_open(w, f)}
        added = self.scan()
        self.propose(added)
        self._run_stack()
        if not self.report.found:
            self.report.notes.append("nothing hidden was found")
        return self.report

    def _run_stack(self) -> None:
        limit = int(self.cfg["actions"]["max_steps"])
        while self.stack and self.report.popped < limit:
            entry = self.stack.pop()
            self.report.popped += 1
            self._handle(entry)
        if self.stack:
            self.report.failures.append(f"stopped after {limit} steps with {len(self.stack)} entries left")

    def _fail(self, aid: str, what: str, status: str, message: str) -> None:
        a = self.graph.actions.get(aid)
        if a is not None:
            a.status, a.message = "failed", f"{status}: {message}"
        line = f"could not {what}: {status} ({message})"
        self.report.failures.append(line)
        self.progress("  " + line)

    def _handle(self, e: StackEntry) -> None:
        self.progress(f"{e.kind} {e.skill} {e.target}")
        if e.kind == "explore" and e.skill == "open":
            self._explore_open(e)
        elif e.kind == "explore" and e.skill in ("pick", "move"):
            self._explore_pick(e)
        elif e.kind == "restore" and e.skill == "close":
            self._restore_close(e.target)
        elif e.kind == "restore" and e.skill == "pick_back":
            self._restore_pick(e.target)

    def _explore_open(self, e: StackEntry) -> None:
        f, aid = e.target, action_id("open", e.target)
        w = wr.unwrap(self.world)
        if f not in self.graph.objects:
            return
        handle = handle_of(f, self.graph)
        if handle in self.memory.nodes:
            self._handle_closed[f] = self.memory.centroid(handle)
            self._frames[f] = fixture_frame(f, handle, self.memory)
        if f in self._initially_open or st.is_open(w, f):  # the joint encoder says it is already open
            self.memory.set_articulated(f, True)
            added = self.perceive([self._inspect_view(f)])
            self.graph.actions[aid].status = "done"
            self.graph.actions[aid].message = "already open: looked inside"
            self.propose(added)
            return
        blockers = [b for b in self.decision.verify("open", f, self.graph, self.memory) if b not in self.actions.moved]
        retries = int(self.cfg["actions"]["obstruction_retries"])
        if blockers and e.tries < retries:  # Algorithm 2: move the obstruction first, put it back after closing
            self.progress(f"  {f} is obstructed by {', '.join(blockers)}")
            for b in blockers:
                self.graph.add_precondition(b, aid)
                self.stack.push(StackEntry("restore", "pick_back", b))
            self.stack.push(StackEntry("explore", "open", f, e.source, e.tries + 1))
            for b in blockers:
                self.stack.push(StackEntry("explore", "move", b))
            return
        r = self.actions.open(f)
        self.report.interactions += r.interactions
        if not r.ok:
            self._fail(aid, f"open the {f}", r.status, r.message)
            return
        self.graph.actions[aid].status, self.graph.actions[aid].message = "done", ""
        self.memory.set_articulated(f, True)
        self.stack.push(StackEntry("restore", "close", f))
        added = self.perceive([self._inspect_view(f), self.perception.scan_view(f"after_open_{f}")])
        lo, hi = self.memory.bbox(f, static_only=True)
        for n in added:
            inside = f in self.graph.out(n, "inside")
            part_inside = (
                self.graph.objects[n].kind == "part"
                and f in self.graph.out(n, "belongs_to")
                and bool(np.all(self.memory.centroid(n) >= lo) and np.all(self.memory.centroid(n) <= hi))
                and self.graph.objects[n].label != "handle"
            )
            if inside or part_inside:
                self.graph.add_edge(aid, n, "reveals")
                self.report.found.append(n)
                self.progress(f"  open {f} revealed {n}")
        self.propose(added)

    def _explore_pick(self, e: StackEntry) -> None:
        obj, aid = e.target, action_id("pick", e.target)
        if obj not in self.graph.objects or obj not in self.memory.nodes:
            return
        support = self.graph.support_of(obj)
        lo, hi = self.memory.bbox(obj)
        if e.skill == "pick":
            self.stack.push(StackEntry("restore", "pick_back", obj))
        twins = self._twins(obj)
        r = self.actions.pick_to_idle(obj, support[1] if support else None, leave_support=e.skill == "move")
        self.report.interactions += r.interactions
        if not r.ok:
            self._fail(aid, f"move the {obj}", r.status, r.message)
            return
        self.graph.actions[aid].status = "done"
        mv = self.actions.moved[obj]
        self._moved_twins[obj] = twins
        for n in [obj, *twins]:
            self.memory.shift(n, mv.now - mv.origin[0])
        box = support[1] if support and support[0] == "inside" and support[1] in self.graph.objects else None
        w = wr.unwrap(self.world)
        # a closed box (its joint encoder) did not hold it: a learned graph can put the counter's cups
        # "inside" a neighbouring cabinet, and the look went to the shut cabinet instead of the spot
        if box is not None and box in w.env.fixtures and st.is_open(w, box) is False:
            box = None
        if box is not None and self.graph.objects[box].kind == "fixture":  # look in from the front, not through the top
            self.world.execute([("goto", box)])  # navigation only: back in front of the open fixture
            here = self._inspect_view(box)
        else:
            here = self._spot_view(mv.origin[0], f"under_{obj}")
        added = self.perceive([here, self.perception.scan_view(f"idle_{obj}")])
        if e.skill == "pick":
            for n in added:
                c = self.memory.centroid(n)
                if np.all(c[:2] >= lo[:2] - 0.01) and np.all(c[:2] <= hi[:2] + 0.01):
                    self.graph.add_edge(aid, n, "reveals")
                    self.report.found.append(n)
                    self.progress(f"  lifting {obj} revealed {n}")
        self.propose(added)

    def _restore_close(self, f: str) -> None:
        r = self.actions.close(f)
        self.report.interactions += r.interactions
        if not r.ok:
            self._fail(action_id("open", f), f"close the {f}", r.status, r.message)
            return
        handle = handle_of(f, self.graph)
        if handle in self.memory.nodes and f in self._handle_closed:
            delta = self._handle_closed[f] - self.memory.centroid(handle)
            if float(np.linalg.norm(delta)) > 0.05 and not math.isnan(float(delta[0])):
                for n in self.graph.into(f, "inside"):  # a drawer's contents slide back in with it
                    if self.memory.nodes[n].kind == "movable" and instance_symbol(f) == "drawer":
                        self.memory.shift(n, delta)
                self.memory.shift(handle, delta)
        frame = self._frames.get(f)
        if frame is not None:  # what was seen behind the front face while open is the fixture's body
            self.memory.promote_transient(f, lambda p: frame.local(p)[:, 0] < -0.02)
        self.memory.set_articulated(f, False)
        self.perceive([self.perception.scan_view(f"closed_{f}")])

    def _restore_pick(self, obj: str) -> None:
        mv = self.actions.moved.get(obj)
        if mv is None:
            return
        r = self.actions.pick_back(obj)
        self.report.interactions += r.interactions
        if not r.ok:
            self._fail(action_id("pick", obj), f"put the {obj} back", r.status, r.message)
            return
        if mv.now is not None:
            for n in [obj, *self._moved_twins.pop(obj, [])]:
                if n in self.memory.nodes:
                    self.memory.shift(n, mv.origin[0] - mv.now)
        self.perceive([self._spot_view(mv.origin[0], f"back_{obj}")])

    # -- interventions -------------------------------------------------------------------------------------
    def update(self, touched: list[str] | None = None) -> ExplorationReport:
        """After a change made outside the robot: re-scan, re-explore what was touched, update the graph."""
        before = self.report.interactions
        w = wr.unwrap(self.world)
        added = self.scan()
        self.propose(added)
        for t in touched or []:
            if t in w.env.fixtures and t in self.onto.group("openable") and t in self.graph.objects:
                aid = action_id("open", t)
                if aid in self.graph.actions:
                    self.graph.actions[aid].status = "pending"
                    self.stack.push(StackEntry("explore", "open", t, handle_of(t, self.graph) or t))
        self._run_stack()
        self.report.notes.append(f"update took {self.report.interactions - before} interactions")
        return self.report

    # -- using the graph ------------------------------------------------------------------------------------
    def exists(self, target: str) -> bool:
        return self.graph.exists(target)

    @property
    def tracks_instances(self) -> bool:
        """Node ids are the world's instance ids (the backend gives instance hints: the oracle); a
        learned backend names nodes itself (``cup_2`` is its second cup, not the world's)."""
        return bool(self.memory.nodes) and all(n.hint is not None for n in self.memory.nodes.values())

    def world_object(self, node: str) -> str | None:
        """The world's object a movable node stands for: an oracle node is the world's instance id; a
        learned node, the movable where it was seen, resolved once (the one ``_world_target`` hands the
        explorer's own actions), None when nothing stands there now."""
        if self.tracks_instances:
            return node
        if node not in self._targets:
            best = self._object_at(node)
            if best is None:
                return None
            self._targets[node] = best
        return self._targets[node]

    def colour_of(self, node: str) -> str | None:
        """The colour word perception saw most often on ``node`` (None when never sure)."""
        n = self.memory.nodes.get(node)
        return n.colour_name if n is not None else None

    def retrieval_plan(
        self, target: str, instances: bool = False, colour: str | None = None, exclude: Iterable[str] = ()
    ) -> list[tuple[str, str]]:
        """Ontology actions that reach ``target``: preconditions, openings, lifts, then the pickup.

        Of several nodes of ``target`` (a learned detector's weak masks of the class on other things
        make more), the one perception was most confident of (``MemoryNode.score``; the oracle's are
        all 1, so its first), not one of ``exclude`` (nodes found to be something else). With
        ``colour`` ("the green cup") the node of that colour is preferred.
        """
        skip = set(exclude)
        ids = [n for n in self.graph.find(target) if n not in skip]
        if not ids:
            raise ExplorationError(f"there is no {target} in the scene graph")
        ids.sort(key=lambda n: -self.memory.nodes[n].score if n in self.memory.nodes else 0.0)
        node = next((n for n in ids if colour and self.colour_of(n) == colour), ids[0])
        if self.graph.objects[node].kind != "movable":
            raise ExplorationError(f"{target} is a {self.graph.objects[node].kind}, not something to pick up")
        name = (lambda s: s) if instances else instance_symbol
        idle = list(self.cfg["actions"]["idle_receptacles"])
        steps: list[tuple[str, str]] = []
        lifted: set[str] = set()

        def lift(obj: str, aid: str | None) -> None:
            sup = self.graph.support_of(obj)
            keep = aid is None or not self.graph.out(aid, "precondition")
            place = sup[1] if sup and sup[1] in idle and keep else None
            place = place or next(r for r in idle if not sup or r != sup[1])
            steps.extend([("goto", name(obj)), ("pickup", name(obj)), ("goto", place), ("place", place)])
            lifted.add(obj)

        for aid in self.graph.retrieval_actions(node):
            a = self.graph.actions[aid]
            if a.action == "open":
                steps += [("goto", name(a.target)), ("open", name(a.target))]
                continue
            lift(a.target, aid)
        # a cover the graph knows only as ``under`` (the lift that revealed it was lost with a learned
        # node that vanished when the same cup was lifted under another name): lift it too
        for cover in self.graph.out(node, "under"):
            if cover not in lifted and self.graph.objects.get(cover) is not None:
                lift(cover, None)
        steps += [("goto", name(node)), ("pickup", name(node))]
        return steps
