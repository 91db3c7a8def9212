"""Dialog acts of the user and the agent's varied phrasings (BEAST paper, Sections 3.3 and 3.7.1).

``classify_dialog_act(text, cfg)`` says whether an utterance is a yes/no answer (rule based, as in the
paper) or something to parse. :class:`DialogManager` draws one phrasing per dialog act from the
lists in ``conf/runtime/agent.yaml`` (acknowledgements, fillers, tips, questions, yes/no questions,
error explanations) with a seeded generator, so a session is reproducible but not repetitive.
"""

from __future__ import annotations

import random
import re
from typing import Any

YES, NO, OTHER = "yes", "no", "other"


def normalise(text: str) -> str:
    text = re.sub(r"[^\w\s'-]", " ", str(text).lower())
    return re.sub(r"\s+", " ", text).strip()


def classify_dialog_act(text: str, cfg: dict[str, Any]) -> str:
    """``yes`` / ``no`` for a boolean answer ("yes", "sure", "no thanks", "yes please"), else ``other``."""
    t = normalise(text)
    t = re.sub(r"^(um+|uh+|well|oh)\s+", "", t)
    t = re.sub(r"\s+(please|thanks|thank you)$", "", t) if t not in cfg["no_words"] else t
    if t in cfg["yes_words"]:
        return YES
    if t in cfg["no_words"]:
        return NO
    return OTHER


class DialogManager:
    """Varied phrasings for each dialog act; tags are filled from keyword arguments."""

    def __init__(self, phrases: dict[str, Any], seed: int = 0):
        self.phrases = phrases
        self.rng = random.Random(seed)
        self._last: dict[str, str] = {}

    def say(self, act: str, **tags: Any) -> str:
        options = self.phrases[act]
        if isinstance(options, dict):  # errors: one list per status
            options = options.get(tags.get("status", ""), options.get("UnsupportedAction", ["Sorry."]))
        choices = [o for o in options if o != self._last.get(act)] or list(options)
        text = self.rng.choice(choices)
        self._last[act] = text
        tags = {k: str(v).replace("_", " ") for k, v in tags.items() if v is not None}
        text = re.sub(r"\{(\w+)\}", lambda m: tags.get(m.group(1), "it"), text)
        return re.sub(r"\b([Aa]) (?=[aeiou])", r"\1n ", text)  # "a apple" -> "an apple"

    def error(self, status: str, obj: str | None, action: str | None = None, detail: str | None = None) -> str:
        """The explanation of a failed action's status. ``errors`` may hold ``"<action>:<status>"``
        lists for a status that means something else per action (a pickup that failed vs a place
        with nothing in the hand), and ``"<action>:<status>:<detail>"`` for one cause of it (a slip)."""
        keys = [f"{action}:{status}:{detail}", f"{action}:{status}", status]
        key = next(k for k in keys if k in self.phrases["errors"] or k == status)
        return self.say("errors", status=key, object=obj or "it")
