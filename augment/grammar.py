"""The augmentation grammar: BEAST's template ``(intro) VERB (desc) OBJ1 (sub clause)
((desc) OBJ2 (sub clause)) (end)`` over the ontology's lexicon and recipes.

Every example is built together with its label and a ``meta`` record (the intent, the slot
bindings, the robot-relative turn, the pattern ids), so that ``benchmarks/audit_labels.py``
can re-derive the label from the recipe table alone.

The wording comes from ``conf/grammar/templates.yaml``; what is held out of training comes
from the data config (``heldout``). A :class:`Wording` is one view of the lexicon: ``train``
(held-out forms removed) or ``heldout`` (held-out forms preferred).
"""

from __future__ import annotations

import random
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from sim.ontology import Ontology

Pair = tuple[str, str]
CATEGORIES = ("complex", "combinations", "compound", "none", "navigation", "unsure")

# Receptacles one puts things "in" (the rest take "on").
_IN_RECEPTACLES = {"cabinet", "drawer", "microwave", "fridge", "sink", "time_machine", "trash_can", "bowl"}
# Clause openings that already act as an intro ("let's ...", "can i have ...").
_SELF_INTRODUCED = (
    "let's",
    "i want you to",
    "i need you to",
    "can i",
    "can you",
    "you should",
    "the power is out",
    "try to",
    "first",
)
_PARTICLES = {"up", "down", "on", "off", "open", "closed", "away", "over"}


class GrammarError(ValueError):
    """A malformed templates file or held-out list."""


@dataclass
class Example:
    instruction: str
    actions: list[Pair]
    category: str
    meta: dict[str, Any]
    heldout_hits: int = 0  # how many held-out elements the wording used

    def key(self) -> str:
        return self.instruction


@dataclass
class Clause:
    """One clause of an instruction: its text, its actions and how they were derived."""

    text: str
    actions: list[Pair]
    meta: dict[str, Any]
    hits: int = 0
    main_object: str | None = None  # what a later "it" may refer to


def _pattern_slots(pattern: str) -> set[str]:
    return set(re.findall(r"\{(\w+)\}", pattern))


@dataclass
class Wording:
    """The lexicon and patterns one split may use."""

    objects: dict[str, list[str]]
    verbs: dict[str, list[str]]
    recipe_verbs: dict[str, list[str]]
    intros: list[str]
    endings: list[str]
    patterns: dict[str, list[tuple[str, str]]]  # section.intent -> [(pattern id, text)]
    heldout_forms: set[str] = field(default_factory=set)
    heldout_patterns: set[str] = field(default_factory=set)
    prefer_heldout: bool = False

    def pick(self, rng: random.Random, forms: list[str]) -> tuple[str, int]:
        """One form; in the heldout view, held-out forms are preferred."""
        if self.prefer_heldout:
            held = [f for f in forms if f in self.heldout_forms]
            if held and rng.random() < 0.75:
                return rng.choice(held), 1
        choice = rng.choice(forms)
        return choice, int(choice in self.heldout_forms)

    def pick_pattern(self, rng: random.Random, key: str) -> tuple[str, str, int]:
        options = self.patterns[key]
        if self.prefer_heldout:
            held = [p for p in options if p[0] in self.heldout_patterns]
            if held and rng.random() < 0.6:
                pid, text = rng.choice(held)
                return pid, text, 1
        pid, text = rng.choice(options)
        return pid, text, int(pid in self.heldout_patterns)


def load_templates(path: str | Path) -> dict[str, Any]:
    p = Path(path)
    if not p.is_file():
        raise GrammarError(f"templates file {p} does not exist; point templates= at conf/grammar/templates.yaml")
    try:
        data = yaml.safe_load(p.read_text())
    except yaml.YAMLError as e:
        raise GrammarError(f"{p}: not valid YAML: {e}") from e
    for key in (
        "intros",
        "endings",
        "compound_connectors",
        "corrections",
        "negations",
        "unknown_verbs",
        "unknown_patterns",
        "simple",
        "none",
        "navigation",
        "complex",
    ):
        if key not in data:
            raise GrammarError(f"{p}: missing section {key!r}")
    return data


def _all_patterns(t: dict[str, Any]) -> dict[str, list[tuple[str, str]]]:
    out: dict[str, list[tuple[str, str]]] = {}
    for section in ("simple", "navigation", "complex"):
        for intent, pats in t[section].items():
            out[f"{section}.{intent}"] = [(f"{section}.{intent}.{i}", s) for i, s in enumerate(pats)]
    for intent, pats in t["none"].items():
        if intent == "recipe":
            for rname, rpats in pats.items():
                out[f"none.recipe.{rname}"] = [(f"none.recipe.{rname}.{i}", s) for i, s in enumerate(rpats)]
        else:
            out[f"none.{intent}"] = [(f"none.{intent}.{i}", s) for i, s in enumerate(pats)]
    out["unknown"] = [(f"unknown.{i}", s) for i, s in enumerate(t["unknown_patterns"])]
    return out


def build_wordings(onto: Ontology, templates: dict[str, Any], heldout: dict[str, Any]) -> tuple[Wording, Wording]:
    """The ``train`` view (held-out wording removed) and the ``heldout`` view."""
    patterns = _all_patterns(templates)
    known_ids = {pid for pats in patterns.values() for pid, _ in pats}
    held_patterns = set(heldout.get("patterns") or [])
    unknown = held_patterns - known_ids
    if unknown:
        raise GrammarError(f"heldout.patterns names unknown pattern ids {sorted(unknown)}")
    for key in ("intros", "endings"):
        missing = set(heldout.get(key) or []) - set(templates[key])
        if missing:
            raise GrammarError(f"heldout.{key} lists {sorted(missing)}, which are not in the templates' {key}")

    held_forms: set[str] = set()
    if heldout.get("synonyms_last", True):
        for table in (onto.object_synonyms, onto.verbs, onto.recipe_verbs):
            for forms in table.values():
                if len(forms) >= 2:
                    held_forms.add(forms[-1])

    def without(forms, held) -> list[str]:
        kept = [f for f in forms if f not in held]
        return kept or list(forms)

    train_patterns = {}
    for key, pats in patterns.items():
        kept = [p for p in pats if p[0] not in held_patterns]
        if not kept:
            raise GrammarError(f"heldout.patterns holds out every pattern of {key}; keep at least one for train")
        train_patterns[key] = kept
    held_intros = set(heldout.get("intros") or [])
    held_endings = set(heldout.get("endings") or [])
    train = Wording(
        objects={k: without(v, held_forms) for k, v in onto.object_synonyms.items()},
        verbs={k: without(v, held_forms) for k, v in onto.verbs.items()},
        recipe_verbs={k: without(v, held_forms) for k, v in onto.recipe_verbs.items()},
        intros=[i for i in templates["intros"] if i not in held_intros],
        endings=[e for e in templates["endings"] if e not in held_endings],
        patterns=train_patterns,
    )
    held = Wording(
        objects={k: list(v) for k, v in onto.object_synonyms.items()},
        verbs={k: list(v) for k, v in onto.verbs.items()},
        recipe_verbs={k: list(v) for k, v in onto.recipe_verbs.items()},
        intros=list(templates["intros"]),
        endings=list(templates["endings"]),
        patterns=patterns,
        heldout_forms=held_forms | held_intros | held_endings,
        heldout_patterns=held_patterns,
        prefer_heldout=True,
    )
    return train, held


class Grammar:
    """Samples labelled instructions of each category from one :class:`Wording`."""

    def __init__(self, onto: Ontology, templates: dict[str, Any], wording: Wording, probs: dict[str, float]):
        self.o = onto
        self.t = templates
        self.w = wording
        self.p = probs
        att = onto.attributes
        self.colours: list[str] = list(att["colours"])
        self.object_colours: dict[str, list[str]] = {k: list(v) for k, v in (att.get("object_colours") or {}).items()}
        self.sizes: list[str] = list(att["sizes"])
        self.robot_relative = {k: list(v) for k, v in att["robot_relative"].items()}
        self.object_relative: list[str] = list(att["object_relative"])
        g = onto.group
        self.movable = list(g("movable"))
        self.fixtures = list(g("fixture"))
        self.nameable = self.fixtures + self.movable

    # -- noun phrases ---------------------------------------------------------------------
    def noun(
        self, rng: random.Random, sym: str, *, allow_turn: bool = True, colour: str | None = None, det: bool = True
    ) -> tuple[str, str | None, int]:
        """``(det) (desc) noun (sub clause)`` for ``sym``; returns text, turn direction, hits."""
        noun, hits = self.w.pick(rng, self.w.objects[sym])
        words = []
        if det:
            words.append(
                rng.choice(["a", "that", "this", "my"]) if rng.random() < self.p["p_determiner_other"] else "the"
            )
        if rng.random() < self.p["p_size"]:
            words.append(rng.choice(self.sizes))
        if colour is not None:
            words.append(colour)
        elif rng.random() < self.p["p_colour"]:
            words.append(rng.choice(self.object_colours.get(sym, self.colours)))
        words.append(noun)
        turn = None
        r = rng.random()
        if allow_turn and r < self.p["p_robot_relative"]:
            direction = rng.choice(list(self.robot_relative))
            words.append(rng.choice(self.robot_relative[direction]))
            turn = None if direction in (None, "null", "None") else direction
        elif r < self.p["p_robot_relative"] + self.p["p_object_relative"]:
            other = rng.choice([s for s in self.nameable if s != sym])
            other_noun, h2 = self.w.pick(rng, self.w.objects[other])
            words += [rng.choice(self.object_relative), "the", other_noun]
            hits += h2
        return " ".join(words), turn, hits

    def verb(self, rng: random.Random, verb: str, np: str) -> str:
        """``verb np``, or ``verb-head np particle`` for phrasal verbs ("pick the mug up")."""
        parts = verb.split()
        if len(parts) == 2 and parts[1] in _PARTICLES and rng.random() < self.p["p_split_particle"]:
            return f"{parts[0]} {np} {parts[1]}"
        return f"{verb} {np}"

    @staticmethod
    def prep(receptacle: str) -> str:
        return "in" if receptacle in _IN_RECEPTACLES else "on"

    def _fill(
        self,
        rng: random.Random,
        pattern: str,
        verb_forms: list[str] | None,
        nps: dict[str, str],
        extra: dict[str, str] | None = None,
    ) -> tuple[str, int]:
        """Realise a pattern: {V} verb, noun phrases, {P} preposition, {C} colour."""
        hits = 0
        text = pattern
        values = dict(extra or {})
        values.update(nps)
        if "{V}" in text:
            verb, h = self.w.pick(rng, verb_forms or [""])
            hits += h
            m = re.search(r"\{V\} \{(\w)\}", text)
            parts = verb.split()
            if re.search(r"\{V\} it\b", text) and len(parts) == 2 and parts[1] in _PARTICLES:
                # a pronoun object always splits a phrasal verb: "cool it down", not "cool down it"
                text = re.sub(r"\{V\} it( " + parts[1] + r")?\b", f"{parts[0]} it {parts[1]}", text, count=1)
            elif m and m.group(1) in values:
                text = text.replace(m.group(0), self.verb(rng, verb, values[m.group(1)]), 1)
            else:
                text = text.replace("{V}", verb)
        for key, value in values.items():
            text = text.replace("{" + key + "}", value)
        leftover = _pattern_slots(text)
        if leftover:
            raise GrammarError(f"pattern {pattern!r} has unfilled slots {sorted(leftover)}")
        return text, hits

    # -- clauses --------------------------------------------------------------------------
    def simple_clause(self, rng: random.Random, action: str | None = None, target: str | None = None) -> Clause:
        """One verb, one object (goto, pickup, place, open, close, toggle)."""
        o = self.o
        action = action or rng.choice(["goto", "pickup", "place", "open", "close", "toggle"])
        if action == "goto":
            target = target or rng.choice(self.nameable)
            key, verbs = "simple.goto", self.w.verbs["goto"]
        elif action == "pickup":
            target = target or rng.choice(self.movable)
            key, verbs = "simple.pickup", self.w.verbs["pickup"]
        elif action == "place":
            target = target or rng.choice(list(o.group("receptacle")))
            key, verbs = "simple.place", self.w.verbs["place"]
        elif action in ("open", "close"):
            target = target or rng.choice([s for s in o.group("openable")])
            key, verbs = f"simple.{action}", self.w.verbs[action]
        elif action == "toggle":
            target = target or rng.choice(list(o.group("toggleable")))
            if target == "button":
                key, verbs = "simple.press", self.w.verbs["press"]
            elif target == "lever":
                key, verbs = "simple.flip", self.w.verbs["flip"]
            else:
                key, verbs = "simple.toggle", self.w.verbs["toggle"]
        else:
            raise ValueError(f"not a simple action: {action}")
        pid, pattern, hits = self.w.pick_pattern(rng, key)
        nps: dict[str, str] = {}
        turn = None
        if action == "place":
            # a bare place: the object is held; X (if named) is the held object, R the target
            held = rng.choice([m for m in self.movable if m != target])
            nps["X"], _, h1 = self.noun(rng, held, allow_turn=False)
            nps["R"], turn, h2 = self.noun(rng, target)
            nps["P"] = self.prep(target)
            hits += h1 + h2
        else:
            colour = rng.choice(["red", "green", "blue"]) if target == "button" and rng.random() < 0.7 else None
            nps["X"], turn, h = self.noun(rng, target, colour=colour)
            hits += h
        text, h = self._fill(rng, pattern, verbs, nps)
        hits += h
        actions = ([("rotate", turn)] if turn else []) + [(action, target)]
        meta = {"intent": f"action:{action}", "slots": {"X": target}, "turn": turn, "patterns": [pid]}
        return Clause(text, actions, meta, hits, main_object=target)

    def recipe_clause(self, rng: random.Random, recipe: str | None = None) -> Clause:
        """An implicit multi-step intent (heat X, put X away in R, ...)."""
        o = self.o
        recipe = recipe or rng.choice(list(self.t["complex"]))
        spec = o.recipes[recipe]
        pid, pattern, hits = self.w.pick_pattern(rng, f"complex.{recipe}")
        bindings: dict[str, str] = {}
        for slot, allowed in spec.slots.items():
            choices = [s for s in allowed if s not in bindings.values()]
            bindings[slot] = rng.choice(choices)
        nps: dict[str, str] = {}
        turn = None
        for slot, sym in bindings.items():
            nps[slot], t, h = self.noun(rng, sym, allow_turn=(turn is None))
            turn = turn or t
            hits += h
        extra = {}
        if "{P}" in pattern:
            extra["P"] = self.prep(bindings.get("R", "table"))
        if "{C}" in pattern:
            extra["C"] = rng.choice(self.colours)
        if "{N}" in pattern:
            extra["N"], h = self.w.pick(rng, self.w.objects[bindings["X"]])
            hits += h
        text, h = self._fill(rng, pattern, self.w.recipe_verbs.get(recipe), nps, extra)
        hits += h
        actions = ([("rotate", turn)] if turn else []) + o.expand(recipe, bindings)
        meta = {"intent": f"recipe:{recipe}", "slots": bindings, "turn": turn, "patterns": [pid]}
        return Clause(text, actions, meta, hits, main_object=bindings.get("X"))

    def none_clause(self, rng: random.Random) -> Clause:
        """Pronouns and elided objects with no antecedent: the object is ``none``."""
        o = self.o
        simple = [k for k in self.t["none"] if k != "recipe"]
        recipes = list(self.t["none"].get("recipe", {}))
        if rng.random() < 0.5:
            action = rng.choice(simple)
            pid, pattern, hits = self.w.pick_pattern(rng, f"none.{action}")
            nps = {}
            if "{X}" in pattern:
                nps["X"], _, h = self.noun(rng, rng.choice(self.movable), allow_turn=False)
                hits += h
            text, h = self._fill(rng, pattern, None, nps)
            meta = {"intent": f"action:{action}", "slots": {"X": "none"}, "turn": None, "patterns": [pid]}
            return Clause(text, [(action, "none")], meta, hits + h)
        recipe = rng.choice(recipes)
        spec = o.recipes[recipe]
        pid, pattern, hits = self.w.pick_pattern(rng, f"none.recipe.{recipe}")
        bindings = {"X": "none"}
        nps: dict[str, str] = {}
        for slot, allowed in spec.slots.items():
            if slot == "X":
                continue
            if "{" + slot + "}" in pattern:
                bindings[slot] = rng.choice(list(allowed))
                nps[slot], _, h = self.noun(rng, bindings[slot], allow_turn=False)
                hits += h
            else:  # "pour it into that": no antecedent for Y either
                bindings[slot] = "none"
        extra = {"C": rng.choice(self.colours)} if "{C}" in pattern else {}
        text, h = self._fill(rng, pattern, self.w.recipe_verbs.get(recipe), nps, extra)
        meta = {"intent": f"recipe:{recipe}", "slots": bindings, "turn": None, "patterns": [pid]}
        return Clause(text, o.expand(recipe, bindings), meta, hits + h)

    def navigation_clause(self, rng: random.Random) -> Clause:
        """rotate / move / look_around / go back, and goto with a robot-relative target."""
        kinds = [
            "left_45",
            "right_45",
            "left_90",
            "right_90",
            "around",
            "forward",
            "backward",
            "look_around",
            "previous",
            "goto_relative",
        ]
        kind = rng.choice(kinds)
        pid, pattern, hits = self.w.pick_pattern(rng, f"navigation.{kind}")
        if kind in ("left_45", "right_45", "left_90", "right_90", "around"):
            text, h = self._fill(rng, pattern, None, {}, {"T": self.w.pick(rng, self.w.verbs["turn"])[0]})
            actions, intent = [("rotate", kind)], "action:rotate"
        elif kind in ("forward", "backward"):
            text, h = self._fill(rng, pattern, self.w.verbs[f"move_{kind}"], {})
            actions, intent = [("move", kind)], "action:move"
        elif kind == "look_around":
            text, h = self._fill(rng, pattern, self.w.verbs["look_around"], {})
            actions, intent = [("look_around", "none")], "action:look_around"
        elif kind == "previous":
            text, h = self._fill(rng, pattern, self.w.verbs["go_back"], {})
            actions, intent = [("goto", "previous")], "action:goto"
        else:
            target = rng.choice(self.nameable)
            direction = rng.choice(["left_45", "right_45"])
            noun, _, h0 = self.noun(rng, target, allow_turn=False)
            noun = f"{noun} {rng.choice(self.robot_relative[direction])}"
            text, h = self._fill(rng, pattern, self.w.verbs["goto"], {"X": noun})
            h += h0
            meta = {"intent": "action:goto", "slots": {"X": target}, "turn": direction, "patterns": [pid]}
            return Clause(text, [("rotate", direction), ("goto", target)], meta, hits + h, main_object=target)
        slot = actions[0][1]
        meta = {"intent": intent, "slots": {"X": slot}, "turn": None, "patterns": [pid]}
        return Clause(text, actions, meta, hits + h)

    def unsure_clause(self, rng: random.Random) -> Clause:
        pid, pattern, hits = self.w.pick_pattern(rng, "unknown")
        target = rng.choice(self.nameable)
        np, _, h = self.noun(rng, target, allow_turn=False)
        text, h2 = self._fill(rng, pattern, None, {"X": np}, {"U": rng.choice(self.t["unknown_verbs"])})
        meta = {"intent": "action:unsure", "slots": {"X": "none"}, "turn": None, "patterns": [pid], "mentions": target}
        return Clause(text, [("unsure", "none")], meta, hits + h + h2)

    def correction_clause(self, rng: random.Random) -> Clause:
        """A correction or negation: only the corrected goal is kept."""
        action = rng.choice(["goto", "pickup", "open", "close"])
        pool = {
            "goto": self.nameable,
            "pickup": self.movable,
            "open": list(self.o.group("openable")),
            "close": list(self.o.group("openable")),
        }[action]
        wrong, right = rng.sample(pool, 2)
        verb_forms = self.w.verbs[action]
        hits = 0
        if rng.random() < 0.5:
            pattern = rng.choice(self.t["corrections"])
            first = self.simple_clause(rng, action, wrong)
            b_np, turn, h = self.noun(rng, right)
            b = b_np if rng.random() < 0.6 else self.verb(rng, self.w.pick(rng, verb_forms)[0], b_np)
            text = pattern.replace("{A}", first.text).replace("{B}", b)
            hits += first.hits + h
            pids = first.meta["patterns"] + ["correction"]
        else:
            pattern = rng.choice(self.t["negations"])
            x_np, _, h1 = self.noun(rng, wrong, allow_turn=False)
            y_np, turn, h2 = self.noun(rng, right)
            verb, h3 = self.w.pick(rng, verb_forms)
            text = pattern.replace("{V}", verb).replace("{X}", x_np).replace("{Y}", y_np)
            hits += h1 + h2 + h3
            pids = ["negation"]
        actions = ([("rotate", turn)] if turn else []) + [(action, right)]
        meta = {
            "intent": f"action:{action}",
            "slots": {"X": right},
            "turn": turn,
            "patterns": pids,
            "corrected_from": wrong,
        }
        return Clause(text, actions, meta, hits, main_object=right)

    def back_reference(self, rng: random.Random, antecedent: str, after: str) -> Clause | None:
        """A simple clause that refers to ``antecedent`` with "it" (go to the cabinet, open it).

        ``after`` is the action of the clause that named the antecedent: after ``pickup mug``
        the only sensible back-reference is putting it somewhere.
        """
        o = self.o
        options = [a for a in ("open", "close", "toggle", "pickup") if o.is_afforded(a, antecedent) and a != after]
        if after == "pickup":
            options = []
        if antecedent in o.group("movable"):
            options.append("place_on")
        if not options:
            return None
        action = rng.choice(options)
        if action == "place_on":
            target = rng.choice([r for r in o.group("receptacle") if r != antecedent])
            r_np, turn, h = self.noun(rng, target)
            text = f"{rng.choice(['put it', 'set it', 'place it', 'leave it'])} {self.prep(target)} {r_np}"
            actions = ([("rotate", turn)] if turn else []) + [("place", target)]
            meta = {"intent": "action:place", "slots": {"X": target}, "turn": turn, "patterns": ["back_reference"]}
            return Clause(text, actions, meta, h)
        verbs = {
            "open": ["open", "swing open"],
            "close": ["close", "shut"],
            "pickup": ["pick up", "grab", "take"],
            "toggle": ["turn on", "switch on", "turn off", "press"],
        }[action]
        v = rng.choice(verbs)
        parts = v.split()
        text = f"{parts[0]} it {parts[1]}" if len(parts) == 2 else f"{v} it"
        meta = {
            "intent": f"action:{action}",
            "slots": {"X": antecedent},
            "turn": None,
            "patterns": ["back_reference"],
            "pronoun": True,
        }
        return Clause(text, [(action, antecedent)], meta, 0)

    # -- whole instructions ---------------------------------------------------------------
    def wrap(self, rng: random.Random, text: str) -> tuple[str, int]:
        """``(intro) text (end)``, lower-cased, spaces tidied."""
        hits = 0
        if rng.random() < self.p["p_intro"] and not text.startswith(_SELF_INTRODUCED):
            intro, h = self.w.pick(rng, self.w.intros)
            text, hits = f"{intro} {text}", hits + h
        if rng.random() < self.p["p_ending"]:
            end, h = self.w.pick(rng, self.w.endings)
            text, hits = f"{text} {end}", hits + h
        text = re.sub(r"\s+", " ", text.replace(" ,", ",")).strip().lower()
        return text, hits

    def sample(self, rng: random.Random, category: str) -> Example:
        if category == "complex":
            parts = [self.recipe_clause(rng)]
        elif category == "combinations":
            parts = [self.correction_clause(rng) if rng.random() < self.p["p_correction"] else self.simple_clause(rng)]
        elif category == "none":
            parts = [self.none_clause(rng)]
        elif category == "navigation":
            parts = [self.navigation_clause(rng)]
        elif category == "unsure":
            parts = [self.unsure_clause(rng)]
        elif category == "compound":
            parts = self.compound_parts(rng)
        else:
            raise ValueError(f"unknown category {category!r}; use one of {CATEGORIES}")
        if len(parts) == 1:
            body = parts[0].text
        else:
            conn = rng.choice(self.t["compound_connectors"])
            body = f"{parts[0].text} {conn} {parts[1].text}"
            if conn == "followed by":  # "A followed by B" reads poorly with a full clause; keep simple
                body = f"first {parts[0].text}, then {parts[1].text}"
        text, hits = self.wrap(rng, body)
        actions = [step for part in parts for step in part.actions]
        meta = {"parts": [p.meta for p in parts]}
        return Example(text, actions, category, meta, hits + sum(p.hits for p in parts))

    def compound_parts(self, rng: random.Random) -> list[Clause]:
        """ "A and then B": two clauses, B sometimes referring back to A's object."""
        r = rng.random()
        first = (
            self.simple_clause(rng)
            if r < 0.6
            else (self.navigation_clause(rng) if r < 0.8 else self.recipe_clause(rng))
        )
        second = None
        if (
            first.main_object
            and first.meta["intent"] in ("action:goto",)
            and rng.random() < self.p["p_pronoun_back_reference"] * 2
        ):
            second = self.back_reference(rng, first.main_object, first.meta["intent"].split(":")[1])
        elif (
            first.main_object
            and first.meta["intent"] == "action:pickup"
            and rng.random() < self.p["p_pronoun_back_reference"]
        ):
            second = self.back_reference(rng, first.main_object, first.meta["intent"].split(":")[1])
        # an independent second clause acts on another object: "grab the can and put the can in
        # the microwave" would label two pickups of one can
        while second is None or (
            second.main_object is not None
            and second.main_object == first.main_object
            and not second.meta.get("pronoun")
        ):
            r = rng.random()
            second = (
                self.simple_clause(rng)
                if r < 0.65
                else (self.navigation_clause(rng) if r < 0.85 else self.recipe_clause(rng))
            )
        return [first, second]
