"""Action history and belief tracking (BEAST paper, Sections 3.7.2 and 3.7.5).

After every batch the agent records a :class:`HistoryEntry` (timestep, robot pose, instruction,
area, objects interacted with or navigated to, the actions that succeeded, the held object) and
updates its :class:`Belief`: which receptacles are open or closed (from its own successful
actions), what it holds (from the metadata), and which objects it has seen and from where (from
the vision backend's detections, never from the simulator's ground truth).

The history resolves ``none`` ("turn it on": the last object interacted with that the action
affords) and "go back to the X" (the pose where X was last seen or used).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from sim.ontology import Ontology

Pose = tuple[float, float, float]


@dataclass
class HistoryEntry:
    timestep: int
    pose: Pose
    instruction: str
    area: str | None  # the fixture area the robot is in (nearest static viewpoint)
    objects: list[str]  # symbols interacted with or navigated to, the held object included
    actions: list[tuple[str, str]]  # the actions that succeeded, as (action, symbol)
    held: str | None


@dataclass
class Sighting:
    pose: Pose  # where the robot stood
    timestep: int
    heading_view: int = 0  # which look-around view saw it (0: straight ahead)


@dataclass
class Belief:
    held: str | None = None  # symbol of the held object
    open: dict[str, bool] = field(default_factory=dict)  # fixture -> open (only what the agent knows)
    seen: dict[str, Sighting] = field(default_factory=dict)  # symbol -> last sighting
    contents: dict[str, str] = field(default_factory=dict)  # object -> receptacle the agent put it in/on

    def see(self, symbols: list[str], pose: Pose, timestep: int, view: int = 0) -> None:
        for s in symbols:
            self.seen[s] = Sighting(pose, timestep, view)


class ActionHistory:
    def __init__(self, onto: Ontology):
        self.onto = onto
        self.entries: list[HistoryEntry] = []

    def __len__(self) -> int:
        return len(self.entries)

    def add(self, entry: HistoryEntry) -> None:
        self.entries.append(entry)

    def last_object_for(self, action: str, exclude: set[str] | None = None) -> str | None:
        """The most recent object interacted with that ``action`` affords (the paper's ``none`` rule)."""
        exclude = exclude or set()
        for entry in reversed(self.entries):
            for sym in reversed(entry.objects):
                if sym in exclude or sym in ("none", "previous") or sym in self.onto.kinds["direction"]:
                    continue
                if self.onto.is_afforded(action, sym):
                    return sym
        return None

    def pose_of(self, symbol: str) -> Pose | None:
        """Where the robot stood when it last interacted with ``symbol``."""
        for entry in reversed(self.entries):
            if symbol in entry.objects:
                return entry.pose
        return None

    def interacted(self) -> list[str]:
        seen: list[str] = []
        for entry in self.entries:
            for s in entry.objects:
                if s not in seen and s in self.onto.object_index and s not in ("none", "previous"):
                    seen.append(s)
        return seen
