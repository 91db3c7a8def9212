"""The action stack (LIFO planning) and the action module's primitives.

The explorer pushes an ``explore`` entry for every proposal and, when an action succeeds, a
``restore`` entry beneath what that action reveals: whatever the perception finds next is pushed
on top, so a cup under a cup, or an object in a container, is explored depth first, and the
greedy restoration (close the door, put the cup back where it was) runs as soon as its subtree is
done. A precondition (Algorithm 2) is pushed as ``restore blocker``, ``retry open``, ``move
blocker``, so the blocker goes back only after the door has been closed again.

Primitives follow the paper: open / close a door or drawer, pick an object to idle space, pick
it back. Each runs ontology actions through ``world.execute`` (``goto`` first when out of reach)
and counts interactions (open, close, pickup, place; ``goto`` is navigation).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from runtime.explore import world_rules as wr
from sim.objects import instance_symbol


@dataclass
class StackEntry:
    kind: str  # explore | restore
    skill: str  # open | pick | close | pick_back
    target: str
    source: str = ""
    tries: int = 0

    def __str__(self) -> str:
        return f"{self.kind}:{self.skill}:{self.target}"


class ActionStack:
    """LIFO of pending explore and restore entries."""

    def __init__(self) -> None:
        self.entries: list[StackEntry] = []

    def push(self, entry: StackEntry) -> None:
        self.entries.append(entry)

    def pop(self) -> StackEntry:
        return self.entries.pop()

    def __len__(self) -> int:
        return len(self.entries)

    def __bool__(self) -> bool:
        return bool(self.entries)

    def pending(self, kind: str, skill: str, target: str) -> bool:
        return any(e.kind == kind and e.skill == skill and e.target == target for e in self.entries)


@dataclass
class Moved:
    """An object the robot moved: where it was grasped (to put it back) and where it is now."""

    obj: str
    origin: tuple[np.ndarray, np.ndarray]
    support: str | None
    idle: str | None = None
    now: np.ndarray | None = None


@dataclass
class PrimitiveResult:
    ok: bool
    status: str
    message: str
    interactions: int
    plan: list[tuple[str, str]] = field(default_factory=list)


class ActionModule:
    """Paper primitives over the Arena-style ``world.execute``."""

    def __init__(self, world: Any, cfg: dict[str, Any]):
        self.world = world
        self.cfg = cfg
        self.idle = list(cfg["actions"]["idle_receptacles"])
        self.moved: dict[str, Moved] = {}
        self.opened: set[str] = set()
        self.log: list[tuple[str, str, str]] = []  # (action, target, status) of every executed action
        # graph node -> what the world is asked to act on (the explorer points a learned node at the
        # object where it saw it; the oracle's node ids are the world's instance ids already)
        self.resolve: Callable[[str], str] = lambda node: node

    def _run(self, steps: list[tuple[str, str]]) -> PrimitiveResult:
        n = 0
        skipped: str | None = None
        for action, target in steps:
            try:
                self.resolve(target)
            except KeyError as e:  # a learned node with nothing where it was seen: nothing to act on
                return PrimitiveResult(False, "TargetInaccessible", str(e).strip("'\""), n)
            if action == "goto" and self._reachable(target):
                skipped = target  # within reach by distance: try from here first
                continue
            res = self.world.execute([(action, self.resolve(target))])[-1]
            self.log.append((action, target, res.status))
            if res.status == "TargetOutOfRange" and skipped is not None:
                # near enough by distance, not for the arm from this side: drive up and retry once
                go = self.world.execute([("goto", self.resolve(skipped))])[-1]
                self.log.append(("goto", skipped, go.status))
                res = self.world.execute([(action, self.resolve(target))])[-1] if go.success else go
                self.log.append((action, target, res.status))
            skipped = None if action != "goto" else skipped
            if action != "goto":
                n += 1
            if not res.success:
                return PrimitiveResult(False, res.status, res.message, n)
        return PrimitiveResult(True, "ActionSuccessful", "", n)

    def _reachable(self, target: str) -> bool:
        w = wr.unwrap(self.world)
        try:
            return w.in_reach(self.resolve(target))
        except (KeyError, ValueError):
            return False

    # -- doors and drawers ---------------------------------------------------------------------
    def open(self, fixture: str) -> PrimitiveResult:
        r = self._run([("goto", fixture), ("open", fixture)])
        if r.ok:
            self.opened.add(fixture)
        return r

    def close(self, fixture: str) -> PrimitiveResult:
        r = self._run([("goto", fixture), ("close", fixture)])
        if r.ok:
            self.opened.discard(fixture)
        return r

    # -- objects -----------------------------------------------------------------------------------
    def pick_to_idle(self, obj: str, support: str | None, leave_support: bool = False) -> PrimitiveResult:
        """Lift ``obj`` and set it down in idle space (its own surface when it has room, unless it must leave it)."""
        w = wr.unwrap(self.world)
        try:
            origin = wr.object_pose(w, self.resolve(obj))
        except KeyError:
            return PrimitiveResult(False, "TargetInaccessible", f"there is no {obj} where it was seen", 0)
        r = self._run([("goto", obj), ("pickup", obj)])
        if not r.ok:
            return r
        self.moved[obj] = Moved(obj, origin, support)
        order = ([support] if support in self.idle and not leave_support else []) + [
            s for s in self.idle if s != support
        ]
        total = r.interactions
        for receptacle in order:
            if receptacle not in w.env.fixtures:
                continue
            r2 = self._run([("goto", receptacle), ("place", receptacle)])
            total += r2.interactions
            if r2.ok:
                self.moved[obj].idle = receptacle
                self.moved[obj].now = wr.object_pose(w, self.resolve(obj))[0]
                return PrimitiveResult(True, r2.status, f"{obj} to idle space on the {receptacle}", total)
        wr.place_at(w, origin[0], origin[1])  # nowhere to set it down: back where it was, not kept in hand
        del self.moved[obj]
        return PrimitiveResult(False, "ReceptacleIsFull", f"no idle space for {obj}", total)

    def pick_back(self, obj: str) -> PrimitiveResult:
        """Put ``obj`` back exactly where it was grasped."""
        mv = self.moved.get(obj)
        if mv is None:
            return PrimitiveResult(True, "ActionSuccessful", f"{obj} was not moved", 0)
        w = wr.unwrap(self.world)
        r = self._run([("goto", obj), ("pickup", obj)])
        if not r.ok:
            return r
        go = self._run([("goto", mv.support)]) if mv.support else PrimitiveResult(False, "", "", 0)
        if not go.ok or not self._spot_in_reach(mv.origin[0]):
            # a learned graph names its own nodes (its plate_2 need not be the world's), and its support
            # can be wrong (a can from the sink said to be on the counter it was set down on: the goto
            # was skipped as in reach and the can put back across the room, clean_deliver-000): drive to
            # the fixture at the spot it was grasped, and never keep holding what is to be put back
            near = self._fixture_near(mv.origin[0])
            if near is not None:
                self._run([("goto", near)])
        wr.place_at(w, mv.origin[0], mv.origin[1])
        self.log.append(("place", mv.support or "none", "ActionSuccessful"))
        del self.moved[obj]
        return PrimitiveResult(True, "ActionSuccessful", f"{obj} back in place", r.interactions + 1)

    def _spot_in_reach(self, pos: np.ndarray) -> bool:
        """Whether the arm reaches the point ``pos`` from where the base stands (``World.in_reach``'s rule)."""
        w = wr.unwrap(self.world)
        x, y, _ = w.base_pose()
        return math.hypot(float(pos[0]) - x, float(pos[1]) - y) <= float(w.cfg["robot"]["reach"])

    def _fixture_near(self, pos: np.ndarray) -> str | None:
        """The fixture whose footprint centre is nearest to ``pos`` on the floor plan."""
        return wr.unwrap(self.world).nearest_fixture(float(pos[0]), float(pos[1]))

    def retrieval_steps(self, skill: str, target: str, idle: str) -> list[tuple[str, str]]:
        """Ontology actions for one ACSG action node in a retrieval plan."""
        sym = instance_symbol(target)
        if skill == "open":
            return [("goto", sym), ("open", sym)]
        return [("goto", sym), ("pickup", sym), ("goto", idle), ("place", idle)]
