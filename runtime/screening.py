"""Screening of user utterances before action prediction (BEAST paper, Section 3.2).

``Screener.screen(utterance)`` returns a :class:`Screened` verdict:

- ``harm``: a harmful request (self-harm, violence), by word list or by similarity to
  harmful examples;
- ``truncated``: the utterance stops mid-phrase ("pick up the"): ask the user to repeat;
- ``ood``: out of domain (weather, medical, legal, travel, ...), by word list or similarity;
- ``in_domain``: it names an action verb or an object of the ontology, or is closest to the
  in-domain examples.

Before any of that, common ASR errors are replaced (``bowl`` heard as ``ball``) by the
confusion table of the ontology, only where the word stands in the slot the real word would
(a noun after a determiner, a verb before its object), so "the red mug" keeps its colour.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from sim.ontology import Ontology, default_ontology

DEFAULT_CONFIG = Path(__file__).resolve().parent.parent / "conf" / "runtime" / "screening.yaml"
_DETERMINERS = {"the", "a", "an", "my", "that", "this", "your", "some"}
_VERB_FOLLOWERS = _DETERMINERS | {"up", "it", "down", "on", "off"}
VERDICTS = ("in_domain", "ood", "harm", "truncated")


@dataclass
class Screened:
    utterance: str
    verdict: str  # one of VERDICTS
    text: str  # the ASR-corrected utterance
    reason: str  # what decided it (for the dialog and for people)

    def to_json(self) -> dict[str, Any]:
        return {"utterance": self.utterance, "verdict": self.verdict, "text": self.text, "reason": self.reason}


def _phrase_in(phrases: list[str], text: str) -> str | None:
    for p in phrases:
        if re.search(rf"(?<![\w-]){re.escape(p)}(?![\w-])", text):
            return p
    return None


class Screener:
    def __init__(
        self,
        onto: Ontology | None = None,
        config: str | Path | dict | None = None,
        encoder_path: str | None = None,
        use_embeddings: bool = True,
    ):
        self.o = onto or default_ontology()
        cfg = config if isinstance(config, dict) else yaml.safe_load(Path(config or DEFAULT_CONFIG).read_text())
        self.cfg = cfg
        self.heard = {w: said for said, forms in self.o.asr_confusions.items() for w in forms}
        self.verbs_said = {"pick", "open"}  # confusions of these are verbs, the rest nouns
        forms = [f for fs in self.o.object_synonyms.values() for f in fs]
        verbs = [f for fs in self.o.verbs.values() for f in fs] + [f for fs in self.o.recipe_verbs.values() for f in fs]
        self.object_words = {w for f in forms for w in f.split()}
        self.object_phrases = sorted(set(forms), key=len, reverse=True)
        self.verb_phrases = sorted(set(verbs), key=len, reverse=True)
        self.use_embeddings = use_embeddings
        self._encoder_path = encoder_path
        self._encoder = None
        self._prototypes: dict[str, np.ndarray] = {}

    def _split_verb(self, text: str) -> str | None:
        """A two-word verb with its object in between: "pick it up", "throw the can away"."""
        for phrase in self.verb_phrases:
            head, _, tail = phrase.partition(" ")
            if (
                tail
                and " " not in tail
                and re.search(rf"\b{re.escape(head)}(?: [\w'-]+){{1,3}} {re.escape(tail)}\b", text)
            ):
                return phrase
        return None

    # -- ASR correction -------------------------------------------------------------------
    def correct_asr(self, text: str) -> str:
        words = text.split()
        for i, w in enumerate(words):
            said = self.heard.get(w)
            if said is None:
                continue
            prev = words[i - 1] if i else ""
            nxt = words[i + 1] if i + 1 < len(words) else ""
            if said in self.verbs_said:  # a verb stands first (or after "please", "can you") before its object
                ok = nxt in _VERB_FOLLOWERS and (i == 0 or prev in {"please", "you", "now", "and", "then"})
            else:
                ok = (
                    w not in self.object_words
                    and (prev in _DETERMINERS or prev in self.o.attributes["colours"])
                    and nxt not in self.object_words
                )
            if ok:
                words[i] = said
        return " ".join(words)

    # -- embeddings -----------------------------------------------------------------------
    def _embed(self, texts: list[str]) -> np.ndarray:
        import torch
        from transformers import AutoModel, AutoTokenizer

        if self._encoder is None:
            from train.predictor.configuration_predictor import default_encoder_path

            path = self._encoder_path or default_encoder_path()
            self._encoder = (AutoTokenizer.from_pretrained(path), AutoModel.from_pretrained(path).eval())
        tok, model = self._encoder
        with torch.no_grad():
            batch = tok(texts, padding=True, truncation=True, max_length=64, return_tensors="pt")
            hidden = model(**batch).last_hidden_state  # [B, T, H]
            mask = batch["attention_mask"].unsqueeze(-1).float()
            pooled = (hidden * mask).sum(1) / mask.sum(1).clamp(min=1.0)  # [B, H]
            return torch.nn.functional.normalize(pooled, dim=-1).numpy()

    def similarities(self, text: str) -> dict[str, float]:
        if not self._prototypes:
            for name in ("harm", "ood", "in_domain"):
                self._prototypes[name] = self._embed(list(self.cfg[f"{name}_examples"]))
        q = self._embed([text])[0]
        return {name: float((bank @ q).max()) for name, bank in self._prototypes.items()}

    # -- the verdict ----------------------------------------------------------------------
    def screen(self, utterance: str) -> Screened:
        raw = utterance if isinstance(utterance, str) else str(utterance)
        norm = re.sub(r"[^\w\s'-]", " ", raw.lower())
        norm = re.sub(r"\s+", " ", norm).strip()
        if not norm:
            return Screened(raw, "truncated", "", "empty utterance: ask the user to repeat")
        text = self.correct_asr(norm)
        harm = _phrase_in(self.cfg["harm_words"], text)
        if harm:
            return Screened(raw, "harm", text, f"harm word {harm!r}")
        last = text.split()[-1]
        if last in self.cfg["truncation_endings"] or text.endswith("please and"):
            return Screened(raw, "truncated", text, f"ends in {last!r}")
        sims: dict[str, float] = {}
        if self.use_embeddings:  # a harmful paraphrase is refused even when it names an object of this world
            sims = self.similarities(text)
            bar = self.cfg.get("harm_min_similarity", self.cfg["min_similarity"])
            if sims["harm"] >= bar and sims["harm"] >= sims["in_domain"] + self.cfg["margin"]:
                return Screened(raw, "harm", text, f"similar to harm examples ({sims['harm']:.2f})")
        # "can you ..." is a modal, not the object can
        obj = _phrase_in(self.object_phrases, re.sub(r"\bcan (?=you\b|i\b|we\b|u\b)", "", text))
        verb = _phrase_in(self.verb_phrases, text) or self._split_verb(text)
        ood = _phrase_in(self.cfg["ood_words"], text)
        if ood and not obj:
            return Screened(raw, "ood", text, f"out-of-domain word {ood!r}")
        if obj:  # an object of this world: in domain (a harmful wording was caught above)
            return Screened(raw, "in_domain", text, f"names {obj!r}")
        if self.use_embeddings:
            best_bad = max(("harm", "ood"), key=lambda k: sims[k])
            if (
                sims[best_bad] >= self.cfg["min_similarity"]
                and sims[best_bad] >= sims["in_domain"] + self.cfg["margin"]
            ):
                return Screened(raw, best_bad, text, f"similar to {best_bad} examples ({sims[best_bad]:.2f})")
        if verb:
            return Screened(raw, "in_domain", text, f"names {verb!r}")
        colour = _phrase_in(list(self.o.attributes["colours"]), text)
        if colour and re.match(r"^(please )?(make|turn|paint|dye|colou?r|change)\b", text):
            return Screened(raw, "in_domain", text, f"asks for the colour {colour!r}")
        if self.use_embeddings and sims["in_domain"] >= self.cfg["min_similarity"]:
            return Screened(raw, "in_domain", text, f"similar to in-domain examples ({sims['in_domain']:.2f})")
        return Screened(raw, "ood", text, "no action or object of this world: ask the user to rephrase")
