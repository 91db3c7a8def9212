"""``beast-augment``: generate the augmented instruction datasets (Hydra stage).

beast-augment                              # paper scale, seed 0, artifacts/data
beast-augment seed=3 out_dir=/tmp/data
beast-augment experiment=small
beast-augment -m seed=1,2 'out_dir=/tmp/data_${seed}' hydra/launcher=joblib
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

import augment.config  # noqa: F401  (registers the structured config)
from augment.generate import PROB_KEYS, SPLITS, generate_splits, summarise, summary_table, to_records
from augment.grammar import GrammarError, load_templates
from sim.files import atomic_directory, atomic_write_json
from sim.ontology import OntologyError, load_ontology
from sim.stage import StageError, run_stage

PROG = "beast-augment"


def validate(cfg: DictConfig) -> None:
    """Input checks that need the composed config (types are checked by the schema)."""
    out = Path(cfg.out_dir)
    if out.exists() and not out.is_dir():
        raise StageError(f"out_dir={out} is a file; give a directory path (it is created if missing)")
    for parent in out.parents:
        if parent.exists():
            if not parent.is_dir():
                raise StageError(f"out_dir={out}: {parent} is a file, so the directory cannot be created")
            break
    sizes = OmegaConf.to_container(cfg.data.sizes)
    for split, value in sizes.items():
        values = value.items() if isinstance(value, dict) else [(None, value)]
        for cat, n in values:
            name = f"data.sizes.{split}" + (f".{cat}" if cat else "")
            if n < 0:
                raise StageError(f"{name}={n}: sizes must be zero or positive")
        total = sum(v for _, v in values)
        if total <= 0:
            raise StageError(f"data.sizes.{split} adds up to {total}: every split needs at least one example")
    for key in PROB_KEYS:
        p = cfg.data[key]
        if not 0.0 <= p <= 1.0:
            raise StageError(f"data.{key}={p}: a probability must be between 0 and 1")
    if cfg.data.p_robot_relative + cfg.data.p_object_relative > 1.0:
        raise StageError("data.p_robot_relative + data.p_object_relative must not exceed 1")
    if not 0.0 <= cfg.data.asr.fraction <= 1.0:
        raise StageError(f"data.asr.fraction={cfg.data.asr.fraction}: must be between 0 and 1")
    unknown = set(cfg.data.asr.splits) - set(SPLITS)
    if unknown:
        raise StageError(f"data.asr.splits names unknown splits {sorted(unknown)}; use some of {list(SPLITS)}")
    if cfg.data.max_attempts_per_example < 1:
        raise StageError("data.max_attempts_per_example must be at least 1")


def write_datasets(out_dir: str | Path, records: dict[str, list[dict[str, Any]]], summary: dict[str, Any]) -> Path:
    """Write the DatasetDict, one JSONL per split and summary.json, atomically as one directory."""
    import json

    import datasets
    from datasets import Dataset, DatasetDict, Features, Sequence, Value

    datasets.disable_progress_bars()  # our own bar covers the work; saving takes well under a second

    features = Features(
        {
            "instruction": Value("string"),
            "actions": Sequence(Sequence(Value("string"))),
            "category": Value("string"),
            "template": Value("string"),
            "asr": Value("bool"),
            "meta": Value("string"),
        }
    )
    with atomic_directory(out_dir) as tmp:
        dd = DatasetDict({split: Dataset.from_list(rows, features=features) for split, rows in records.items()})
        # a fingerprint from the content, so that the same seed gives the same bytes
        import hashlib

        for split, ds in dd.items():
            digest = hashlib.sha256(json.dumps(records[split], sort_keys=True).encode()).hexdigest()[:16]
            ds._fingerprint = digest
        dd.save_to_disk(str(tmp / "hf"))
        for split, rows in records.items():
            with open(tmp / f"{split}.jsonl", "w") as f:
                for row in rows:
                    f.write(json.dumps(row, sort_keys=True) + "\n")
        atomic_write_json(tmp / "summary.json", summary)
    return Path(out_dir)


def augment(cfg: DictConfig) -> dict[str, Any]:
    """Generate, summarise and write every split; returns the summary."""
    t0 = time.perf_counter()
    try:
        onto = load_ontology(cfg.ontology_dir)
        templates = load_templates(cfg.templates)
        data_cfg = OmegaConf.to_container(cfg.data, resolve=True)
        data = generate_splits(onto, templates, data_cfg, seed=int(cfg.seed), progress=bool(cfg.progress))
    except (OntologyError, GrammarError) as e:
        raise StageError(str(e)) from e
    summary = summarise(onto, data)
    summary["seed"] = int(cfg.seed)
    summary["generation_seconds"] = round(time.perf_counter() - t0, 3)
    records = {split: to_records(data.splits[split]) for split in SPLITS}
    write_datasets(cfg.out_dir, records, {k: v for k, v in summary.items() if k != "generation_seconds"})
    print(summary_table(summary))
    print(
        f"wrote {summary['total']} examples to {cfg.out_dir} (hf/, <split>.jsonl, summary.json) "
        f"in {time.perf_counter() - t0:.1f}s"
    )
    return summary


def main() -> None:
    run_stage(PROG, "augment", augment, validate)


if __name__ == "__main__":
    main()
