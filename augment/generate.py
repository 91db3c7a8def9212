"""Generate the augmented instruction splits and their summary.

``generate_splits`` is the work function behind ``beast-augment``: importable and testable
without the CLI. Splits (DESIGN.md): ``train`` (a mix of every category), the validation
sub-splits ``unsure none navigation compound complex combinations`` (one category each, in
the train wording), and ``heldout`` (a mix, in wording that never appears in train).
"""

from __future__ import annotations

import json
import random
from collections import Counter
from dataclasses import dataclass
from typing import Any

from tqdm import tqdm

from augment.grammar import CATEGORIES, Example, Grammar, build_wordings
from augment.noise import add_asr_noise
from sim.ontology import Ontology

VALIDATION_SPLITS = ("unsure", "none", "navigation", "compound", "complex", "combinations")
SPLITS = ("train", *VALIDATION_SPLITS, "heldout")
PROB_KEYS = (
    "p_intro",
    "p_ending",
    "p_colour",
    "p_size",
    "p_object_relative",
    "p_robot_relative",
    "p_determiner_other",
    "p_split_particle",
    "p_pronoun_back_reference",
    "p_correction",
)


@dataclass
class GeneratedData:
    splits: dict[str, list[Example]]
    duplicates_within: dict[str, int]


def split_plan(sizes: dict[str, Any]) -> dict[str, dict[str, int]]:
    """split -> {category: count}; validation sub-splits hold one category each."""
    plan: dict[str, dict[str, int]] = {}
    for split in SPLITS:
        value = sizes[split]
        plan[split] = {split: int(value)} if split in VALIDATION_SPLITS else {c: int(value[c]) for c in CATEGORIES}
    return plan


def _sample_split(
    grammar: Grammar,
    rng: random.Random,
    counts: dict[str, int],
    *,
    forbidden: set[str],
    min_hits: int,
    attempts: int,
    bar: tqdm | None,
) -> tuple[list[Example], int]:
    out: list[Example] = []
    seen: set[str] = set()
    dups = 0
    for category, n in counts.items():
        for _ in range(n):
            for _try in range(attempts):
                ex = grammar.sample(rng, category)
                if ex.instruction in seen or ex.instruction in forbidden or ex.heldout_hits < min_hits:
                    continue
                break
            else:
                # the wording space is exhausted for this category: keep a within-split duplicate
                # (never a forbidden one) and count it in the summary
                while ex.instruction in forbidden or ex.heldout_hits < min_hits:
                    ex = grammar.sample(rng, category)
                dups += 1
            seen.add(ex.instruction)
            out.append(ex)
            if bar is not None:
                bar.update(1)
    return out, dups


def _cover_pairs(
    grammar: Grammar, rng: random.Random, onto: Ontology, examples: list[Example], attempts: int = 20000
) -> list[Example]:
    """Extra train examples for any legal pair the random draw missed."""
    have = {tuple(step) for ex in examples for step in ex.actions}
    missing = set(onto.legal_pairs()) - have
    seen = {ex.instruction for ex in examples}
    extra: list[Example] = []
    for _ in range(attempts):
        if not missing:
            break
        ex = grammar.sample(rng, rng.choice(CATEGORIES))
        hit = missing & {tuple(s) for s in ex.actions}
        if hit and ex.instruction not in seen:
            extra.append(ex)
            seen.add(ex.instruction)
            missing -= hit
    return extra


def generate_splits(
    onto: Ontology, templates: dict[str, Any], data: dict[str, Any], seed: int, progress: bool = True
) -> GeneratedData:
    train_w, held_w = build_wordings(onto, templates, data["heldout"])
    probs = {k: float(data[k]) for k in PROB_KEYS}
    g_train = Grammar(onto, templates, train_w, probs)
    g_held = Grammar(onto, templates, held_w, probs)
    plan = split_plan(data["sizes"])
    total = sum(sum(c.values()) for c in plan.values())
    attempts = int(data["max_attempts_per_example"])
    asr = data["asr"]
    splits: dict[str, list[Example]] = {}
    dups: dict[str, int] = {}
    with tqdm(total=total, desc="beast-augment", unit="ex", disable=not progress, leave=False) as bar:
        for split in SPLITS:
            rng = random.Random(f"{seed}:{split}")
            heldout = split == "heldout"
            examples, dups[split] = _sample_split(
                g_held if heldout else g_train,
                rng,
                plan[split],
                forbidden={ex.instruction for ex in splits["train"]} if heldout else set(),
                min_hits=int(data["heldout"]["min_heldout_elements"]) if heldout else 0,
                attempts=attempts,
                bar=bar,
            )
            if split == "train":
                examples += _cover_pairs(g_train, rng, onto, examples)
            if split in asr["splits"]:
                noise_rng = random.Random(f"{seed}:{split}:asr")
                for ex in examples:
                    if noise_rng.random() < asr["fraction"]:
                        ex.instruction = add_asr_noise(
                            ex.instruction, noise_rng, onto, asr["p_confusion"], asr["p_drop"], asr["p_disfluency"]
                        )
                        ex.meta["asr"] = True
            splits[split] = examples
    return GeneratedData(splits, dups)


def to_records(examples: list[Example]) -> list[dict[str, Any]]:
    """Rows in the external-file format (DESIGN.md) plus provenance fields."""
    return [
        {
            "instruction": ex.instruction,
            "actions": [list(step) for step in ex.actions],
            "category": ex.category,
            "template": "+".join(pid for part in ex.meta["parts"] for pid in part["patterns"]),
            "asr": bool(ex.meta.get("asr", False)),
            "meta": json.dumps(ex.meta, sort_keys=True),
        }
        for ex in examples
    ]


def summarise(onto: Ontology, data: GeneratedData) -> dict[str, Any]:
    """Counts per split, action, object and category; pair coverage; cross-split duplicates."""
    legal = set(onto.legal_pairs())
    train_text = {ex.instruction for ex in data.splits["train"]}
    out: dict[str, Any] = {"splits": {}, "train_pair_coverage": {}, "duplicates_with_train": {}}
    for split, examples in data.splits.items():
        actions = Counter(a for ex in examples for a, _ in ex.actions)
        objects = Counter(o for ex in examples for _, o in ex.actions)
        pairs = {tuple(s) for ex in examples for s in ex.actions}
        out["splits"][split] = {
            "n": len(examples),
            "by_category": dict(sorted(Counter(ex.category for ex in examples).items())),
            "by_action": dict(sorted(actions.items())),
            "by_object": dict(sorted(objects.items())),
            "mean_length": round(sum(len(ex.actions) for ex in examples) / max(len(examples), 1), 3),
            "asr_noisy": sum(bool(ex.meta.get("asr")) for ex in examples),
            "pairs_covered": len(pairs & legal),
            "duplicates_within": data.duplicates_within.get(split, 0),
        }
        if split != "train":
            out["duplicates_with_train"][split] = sum(ex.instruction in train_text for ex in examples)
    covered = {tuple(s) for ex in data.splits["train"] for s in ex.actions}
    out["train_pair_coverage"] = {
        "legal_pairs": len(legal),
        "covered": len(covered & legal),
        "missing": sorted(f"{a} {o}" for a, o in legal - covered),
        "illegal_seen": sorted(f"{a} {o}" for a, o in covered - legal),
    }
    out["total"] = sum(len(v) for v in data.splits.values())
    return out


def summary_table(summary: dict[str, Any]) -> str:
    """The summary as a Markdown table (printed by beast-augment)."""
    cats = list(CATEGORIES)
    head = "| split | n | " + " | ".join(cats) + " | mean len | pairs | asr | dup w/ train |"
    lines = [head, "|" + "---|" * (len(cats) + 6)]
    for split, s in summary["splits"].items():
        row = [split, str(s["n"])] + [str(s["by_category"].get(c, 0)) for c in cats]
        row += [
            f"{s['mean_length']:.2f}",
            str(s["pairs_covered"]),
            str(s["asr_noisy"]),
            str(summary["duplicates_with_train"].get(split, "-")),
        ]
        lines.append("| " + " | ".join(row) + " |")
    cov = summary["train_pair_coverage"]
    lines.append("")
    lines.append(
        f"train covers {cov['covered']}/{cov['legal_pairs']} legal action-object pairs"
        + (f"; missing: {', '.join(cov['missing'])}" if cov["missing"] else "")
        + f"; {summary['total']} examples in all"
    )
    return "\n".join(lines)
