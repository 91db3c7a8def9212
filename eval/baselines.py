"""Two baselines evaluated beside the action predictor.

- :class:`KeywordRuleParser`: the verb and object lexicon of the ontology plus its recipes,
  applied clause by clause with a handful of rules (what a team without a learned model
  would write).
- :class:`NearestNeighbourParser`: retrieval over the train instructions with the same
  sentence encoder as the predictor (mean-pooled MiniLM, cosine similarity); the answer is
  the label of the most similar train instruction.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence

import numpy as np

from sim.ontology import Ontology

Pair = tuple[str, str]
_SPLIT = re.compile(
    r"\s*(?:,\s*and then|,\s*then|,\s*after that|\band then\b|\band after that\b|\band next\b|"
    r"\band also\b|\band afterwards\b|\bfollowed by\b|\bthen\b|\band\b)\s*"
)
_CORRECTION = re.compile(r"\b(?:no|sorry|actually|wait|i mean|i meant|instead of|instead|not)\b")
# words that signal a recipe without its verb ("make the bread warm", "get the mug cold")
_RECIPE_CUES = [
    (r"\b(?:warm|hot)\b", "heat"),
    (r"\b(?:cold|chilled)\b", "chill"),
    (r"\bwith water\b|\bsome water\b", "fill"),
    (r"\bgarbage\b|\btrash\b", "throw_away"),
    (r"\bpour\b|\bempty\b|\btip\b", "pour_into"),
    (r"\bcome back\b|\bbring it back\b", "bring_from"),
    (r"\bbring\b.*\bto me\b|\bcan i have\b", "bring_me"),
    (r"\bbroken\b|\btime machine\b.*\bturn it on\b", "repair"),
    (r"\bpower\b", "power_on"),
]
_GOTO_CUES = re.compile(r"\btake me to\b|\bmake your way to\b")
_PRONOUN = re.compile(r"\b(?:it|that|this one|them)\b")


class KeywordRuleParser:
    def __init__(self, onto: Ontology):
        self.o = onto
        forms = [(form, sym) for sym, fs in onto.object_synonyms.items() for form in fs]
        self.object_forms = sorted(forms, key=lambda f: -len(f[0]))
        self.recipe_forms = sorted(
            ((v, r) for r, vs in onto.recipe_verbs.items() for v in vs), key=lambda f: -len(f[0])
        )
        self.verb_forms = sorted(((v, k) for k, vs in onto.verbs.items() for v in vs), key=lambda f: -len(f[0]))
        rel = onto.attributes["robot_relative"]
        self.turns = [(p, d) for d, ps in rel.items() if d not in (None, "null") for p in ps]

    def objects_in(self, text: str) -> list[str]:
        """Objects named in ``text``, in order of mention (longest synonym wins)."""
        found: list[tuple[int, str]] = []
        taken = [False] * len(text)
        for form, sym in self.object_forms:
            for m in re.finditer(rf"\b{re.escape(form)}\b", text):
                if not any(taken[m.start() : m.end()]):
                    found.append((m.start(), sym))
                    for i in range(m.start(), m.end()):
                        taken[i] = True
        return [sym for _, sym in sorted(found)]

    def _find(self, forms: list[tuple[str, str]], text: str) -> str | None:
        best = None
        for form, key in forms:
            m = re.search(rf"\b{re.escape(form)}\b", text)
            if m and (best is None or m.start() < best[0]):
                best = (m.start(), key)
        return best[1] if best else None

    def clause(self, text: str) -> list[Pair]:
        o = self.o
        objs = self.objects_in(text)
        if _CORRECTION.search(text) and len(objs) >= 2:
            # "X, no, Y" keeps Y; "Y not X" keeps Y
            keep = (
                objs[0]
                if re.search(r"\bnot\b", text)
                and not text.startswith(("not", "don't", "do not"))
                and "instead" not in text
                else objs[-1]
            )
            objs = [keep]
        turn = next((d for p, d in self.turns if p in text), None)
        # verbs are looked for with the object names blanked out ("rubbish bin" is not "bin it")
        bare = text
        for form, _ in self.object_forms:
            bare = re.sub(rf"\b{re.escape(form)}\b", " _ ", bare)
        original, text = text, bare
        out: list[Pair] = [("rotate", turn)] if turn else []
        movables = [s for s in objs if s in o.group("movable")]
        recipe = self._find(self.recipe_forms, text)
        if recipe is None:  # a verb that is also an object name: "microwave the bread"
            recipe = next(
                (
                    r
                    for form, r in self.recipe_forms
                    if re.search(rf"\b{re.escape(form)} (?:the|a|my|this|that|it)\b", original)
                ),
                None,
            )
        if (
            recipe == "bring_me"
            and re.search(r"\b(?:from|out of)\b", text)
            and any(s in o.group("openable_receptacle") for s in objs)
        ):
            recipe = "bring_from"
        if recipe is None:
            recipe = next((r for cue, r in _RECIPE_CUES if re.search(cue, text)), None)
        if recipe is not None:
            spec = o.recipes[recipe]
            bindings: dict[str, str] = {}
            for slot, allowed in spec.slots.items():
                cands = [s for s in objs if s in allowed and s not in bindings.values()]
                bindings[slot] = cands[0] if cands else "none"
            return out + o.expand(recipe, bindings)
        verb = "goto" if _GOTO_CUES.search(text) else self._find(self.verb_forms, text)
        if re.search(r"\b(?:open|closed)\b$", text.split(",")[0].strip()) or re.search(r"\b_ open\b", text):
            verb = "open"
        first = objs[0] if objs else "none"
        if verb is None:
            if re.search(r"\bput\b|\bset\b|\bleave\b", text):
                receptacles = [s for s in objs if s in o.group("receptacle")]
                if receptacles and movables and re.search(r"\bdown\b", text) is None and movables[0] != receptacles[-1]:
                    r = receptacles[-1]
                    name = "put_away" if r in o.group("openable_receptacle") else "put_on"
                    return out + o.expand(name, {"X": movables[0], "R": r})
                return out + [("place", receptacles[-1] if receptacles else "none")]
            if re.search(r"\bturn\b", text) and re.search(r"\bleft\b|\bright\b|\baround\b", text):
                verb = "turn"
            else:
                return out + [("unsure", "none")]
        if verb == "turn" or verb == "rotate":
            angle = "90" if "90" in text or "hard" in text or "quarter" in text else "45"
            if "around" in text or "180" in text:
                return [("rotate", "around")]
            side = "left" if "left" in text else "right"
            return [("rotate", f"{side}_{angle}")]
        if verb in ("move_forward", "move_backward"):
            return [("move", verb.split("_")[1])]
        if verb == "look_around":
            return [("look_around", "none")]
        if verb == "go_back":
            return [("goto", "previous")]
        action = {"press": "toggle", "flip": "toggle"}.get(verb, verb)
        if action == "place":
            receptacles = [s for s in objs if s in o.group("receptacle")]
            return out + [("place", receptacles[-1] if receptacles else "none")]
        target = first if objs and not (_PRONOUN.search(text) and not objs) else "none"
        if not o.is_afforded(action, target):
            target = next((s for s in objs if o.is_afforded(action, s)), "none")
        if not o.is_afforded(action, target):
            return out + [("unsure", "none")]
        return out + [(action, target)]

    def parse(self, text: str) -> list[Pair]:
        text = re.sub(r"\s+", " ", text.lower()).strip()
        clauses = [c for c in _SPLIT.split(text) if c.strip()]
        out: list[Pair] = []
        antecedent = None
        for c in clauses or [text]:
            steps = self.clause(c)
            # "go to the cabinet and open it": the pronoun takes the earlier object
            if antecedent and steps and steps[-1][1] == "none" and self.o.is_afforded(steps[-1][0], antecedent):
                steps[-1] = (steps[-1][0], antecedent)
            out += steps
            named = [s for _, s in steps if s in self.o.object_synonyms]
            antecedent = named[-1] if named else antecedent
        return out or [("unsure", "none")]


class NearestNeighbourParser:
    """Label of the most similar train instruction (cosine over mean-pooled encoder states).

    ``embed`` maps texts to L2-normalised vectors ``[N, H]``; :func:`mean_pooled` makes one
    from the predictor's cached encoder states, :meth:`from_encoder` runs the encoder itself.
    """

    def __init__(
        self,
        embed: Callable[[list[str]], np.ndarray],
        train_texts: Sequence[str],
        train_labels: Sequence[Sequence[Pair]],
    ):
        self.embed = embed
        self.labels = [[tuple(s) for s in lab] for lab in train_labels]
        self.bank = embed(list(train_texts))  # [N, H]

    @classmethod
    def from_encoder(
        cls,
        encoder_path: str,
        train_texts: Sequence[str],
        train_labels: Sequence[Sequence[Pair]],
        batch_size: int = 64,
        max_length: int = 64,
    ) -> NearestNeighbourParser:
        import torch
        from transformers import AutoModel, AutoTokenizer

        tok = AutoTokenizer.from_pretrained(encoder_path)
        model = AutoModel.from_pretrained(encoder_path).eval()

        def embed(texts: list[str]) -> np.ndarray:
            out = []
            with torch.no_grad():
                for i in range(0, len(texts), batch_size):
                    batch = tok(
                        texts[i : i + batch_size],
                        padding=True,
                        truncation=True,
                        max_length=max_length,
                        return_tensors="pt",
                    )
                    hidden = model(**batch).last_hidden_state  # [B, T, H]
                    mask = batch["attention_mask"].unsqueeze(-1).float()  # [B, T, 1]
                    pooled = (hidden * mask).sum(1) / mask.sum(1).clamp(min=1.0)  # [B, H]
                    out.append(torch.nn.functional.normalize(pooled, dim=-1).numpy())
            return np.concatenate(out) if out else np.zeros((0, model.config.hidden_size), np.float32)

        return cls(embed, train_texts, train_labels)

    def parse_batch(self, texts: list[str]) -> list[list[Pair]]:
        q = self.embed(texts)  # [M, H]
        best = (q @ self.bank.T).argmax(axis=1)
        return [list(self.labels[i]) for i in best]


def mean_pooled(cached) -> Callable[[list[str]], np.ndarray]:
    """An ``embed`` function over cached encoder states (``CachedEncodings``): masked mean, L2-normalised."""

    def embed(texts: list[str]) -> np.ndarray:
        vecs = np.stack([cached.get(t).float().mean(0).numpy() for t in texts]) if texts else np.zeros((0, 1))
        return vecs / np.linalg.norm(vecs, axis=1, keepdims=True).clip(min=1e-12)

    return embed
