"""The agent's action queue and the paper's three batch rules (BEAST paper, Section 3.6).

Actions are pushed to the front or the back; :meth:`ActionQueue.pop_batch` pops the next executable
batch, which is one of

1. ``{LIGHT_DIALOG_ACT, not LIGHT_DIALOG_ACT}``: a spoken filler with the one world-changing action;
2. ``{not LIGHT_DIALOG_ACT}``: one world-changing action;
3. ``{ANY_ACTION, LOOK_AROUND}``: a look-around does not change the world and joins any batch,

so every world-changing action acts on the observation returned after the previous batch.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

SAY = "say"  # a light dialog act: the agent speaks while it works
LOOK_AROUND = "look_around"


@dataclass
class AgentAction:
    action: str  # an ontology action, or ``say``
    target: str = "none"  # ontology symbol, exact instance id (``cup_2``), or the text to say
    instruction: str = ""  # the utterance it came from (grounding reads colours and references from it)
    colour: str | None = None  # the colour of the object to ground (``red`` for "the red mug")
    origin: str = "predictor"  # predictor | rules | recovery | find | plan | history
    retries: int = 0
    meta: dict[str, Any] = field(default_factory=dict)

    @property
    def is_light_dialog(self) -> bool:
        return self.action == SAY

    @property
    def is_look_around(self) -> bool:
        return self.action == LOOK_AROUND

    def __str__(self) -> str:
        return f"say {self.target!r}" if self.is_light_dialog else f"{self.action} {self.target}"


class ActionQueue:
    def __init__(self, actions: Iterable[AgentAction] = ()):
        self._q: deque[AgentAction] = deque(actions)

    def __len__(self) -> int:
        return len(self._q)

    def __iter__(self):
        return iter(list(self._q))

    def push_back(self, actions: AgentAction | Iterable[AgentAction]) -> None:
        self._q.extend([actions] if isinstance(actions, AgentAction) else list(actions))

    def push_front(self, actions: AgentAction | Iterable[AgentAction]) -> None:
        items = [actions] if isinstance(actions, AgentAction) else list(actions)
        self._q.extendleft(reversed(items))

    def pop(self) -> AgentAction:
        return self._q.popleft()

    def peek(self) -> AgentAction | None:
        return self._q[0] if self._q else None

    def remove(self, drop: Callable[[AgentAction], bool]) -> list[AgentAction]:
        """Take out the queued actions ``drop`` says to, keeping the others' order; the ones taken."""
        gone = [a for a in self._q if drop(a)]
        self._q = deque(a for a in self._q if not drop(a))
        return gone

    def clear(self) -> list[AgentAction]:
        dropped = list(self._q)
        self._q.clear()
        return dropped

    def pop_batch(self) -> list[AgentAction]:
        """The next batch by the three rules; empty when the queue is."""
        if not self._q:
            return []
        batch = [self.pop()]
        if batch[0].is_light_dialog:  # rule 1: a filler goes with the action it announces
            while self._q and self._q[0].is_light_dialog:
                batch.append(self.pop())
            if self._q and not self._q[0].is_look_around:
                batch.append(self.pop())
        if self._q and self._q[0].is_look_around and not batch[-1].is_look_around:  # rule 3
            batch.append(self.pop())
        return batch
