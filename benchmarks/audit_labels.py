"""Label audit of an augmented data directory (the output of ``beast-augment``).

For every row it re-derives the label from the row's provenance (``meta``: intent, slot
bindings, robot-relative turn) and the recipe table in ``conf/ontology/recipes.yaml``, read
here directly rather than through the generator's code; checks that every pair is afforded;
and checks that each bound object is named in the text by one of its synonyms. It also
counts exact duplicates between train and every other split.

    python benchmarks/audit_labels.py [DATA_DIR] [--ontology conf/ontology]

Prints a table and exits 1 if any label mismatches (0 is the bar), or if heldout shares an
exact instruction with train.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from sim.ontology import load_ontology  # noqa: E402

SPLITS = ("train", "unsure", "none", "navigation", "compound", "complex", "combinations", "heldout")
NOT_NAMED = {"none", "previous", "left_45", "left_90", "right_45", "right_90", "around", "forward", "backward"}


def derive(meta: dict, recipes: dict, afforded_none: set[str]) -> list[list[str]]:
    """The label that the row's intent and bindings imply, from the recipe table alone."""
    out: list[list[str]] = []
    for part in meta["parts"]:
        kind, name = part["intent"].split(":", 1)
        if part.get("turn"):
            out.append(["rotate", part["turn"]])
        if kind == "action":
            out.append([name, part["slots"]["X"]])
            continue
        for action, target in recipes[name]["steps"]:
            obj = part["slots"].get(target, target)
            if obj == "none" and action not in afforded_none:
                continue  # "goto none" has no destination: the recipe drops it
            out.append([action, obj])
    return out


def audit(data_dir: Path, ontology_dir: Path) -> dict:
    onto = load_ontology(ontology_dir)
    recipes = yaml.safe_load((ontology_dir / "recipes.yaml").read_text())["recipes"]
    afforded_none = {a for a in onto.actions if onto.is_afforded(a, "none")}
    synonyms = {k: list(v) for k, v in onto.object_synonyms.items()}
    fillers = set(onto.fillers)
    heard = {w: said for said, forms in onto.asr_confusions.items() for w in forms}
    train_texts: set[str] = set()
    report = {}
    for split in SPLITS:
        path = data_dir / f"{split}.jsonl"
        if not path.is_file():
            raise SystemExit(f"audit: {path} is missing; run beast-augment out_dir={data_dir} first")
        rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
        mismatches, illegal, unnamed, examples = 0, 0, 0, []
        for row in rows:
            meta = json.loads(row["meta"])
            expected = derive(meta, recipes, afforded_none)
            if expected != row["actions"]:
                mismatches += 1
                if len(examples) < 5:
                    examples.append({"instruction": row["instruction"], "label": row["actions"], "derived": expected})
            if onto.validate_sequence(row["actions"]) is not None:
                illegal += 1
            text = row["instruction"]
            if row.get("asr"):  # undo the noise that may fall inside a name: mishearing, filler, repeat
                words = [heard.get(w, w) for w in text.split() if w not in fillers]
                text = " ".join(w for i, w in enumerate(words) if i == 0 or w != words[i - 1])
            for part in meta["parts"]:
                for sym in part["slots"].values():
                    if sym in NOT_NAMED:
                        continue
                    if not any(re.search(rf"\b{re.escape(form)}\b", text) for form in synonyms[sym]):
                        unnamed += 1
        dup = 0 if split == "train" else sum(r["instruction"] in train_texts for r in rows)
        if split == "train":
            train_texts = {r["instruction"] for r in rows}
        report[split] = {
            "n": len(rows),
            "label_mismatches": mismatches,
            "illegal_pairs": illegal,
            "slot_not_named_in_text": unnamed,
            "exact_duplicates_with_train": dup,
            "examples": examples,
        }
    return report


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("data_dir", nargs="?", default="artifacts/data", type=Path)
    ap.add_argument("--ontology", default=ROOT / "conf" / "ontology", type=Path)
    ap.add_argument("--json", type=Path, help="also write the report as JSON here")
    args = ap.parse_args()
    report = audit(args.data_dir, args.ontology)
    print("| split | n | label mismatches | illegal pairs | slot not named | exact dup with train |")
    print("|---|---|---|---|---|---|")
    for split, r in report.items():
        dup = "-" if split == "train" else r["exact_duplicates_with_train"]
        print(
            f"| {split} | {r['n']} | {r['label_mismatches']} | {r['illegal_pairs']} | "
            f"{r['slot_not_named_in_text']} | {dup} |"
        )
        for ex in r["examples"]:
            print(f"    mismatch: {ex['instruction']!r}: label {ex['label']} but recipe gives {ex['derived']}")
    if args.json:
        args.json.write_text(json.dumps(report, indent=2))
    bad = sum(r["label_mismatches"] + r["illegal_pairs"] for r in report.values())
    bad += report["heldout"]["exact_duplicates_with_train"]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
