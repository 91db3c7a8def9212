"""``beast-eval``: evaluate the packaged action predictor (Hydra stage).

    beast-eval                                    every validation split of artifacts/data
    beast-eval external=my.jsonl out=/tmp/ev      DIR/metrics.json with n, parallel, full_sequence, by_category
    beast-eval max_examples=500 baselines=[rule]
    beast-eval predictor=false explore.enabled=true   the RoboEXP suites (explore.backend=maskrcnn ...)

Writes ``out/metrics.json``, ``out/report.md`` and PNG figures, and prints Table 1; with
``explore.enabled`` also ``out/exploration.{json,md,png}`` and the exploration tables.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

from omegaconf import DictConfig

import eval.config  # noqa: F401  (registers the structured config)
from sim.files import atomic_directory, atomic_write_json, atomic_write_text
from sim.stage import StageError, run_stage

PROG = "beast-eval"
KNOWN_SPLITS = ("unsure", "none", "navigation", "compound", "complex", "combinations", "heldout", "trajectory_val")
KNOWN_BASELINES = ("rule", "nearest_neighbour")


def validate(cfg: DictConfig) -> None:
    if not cfg.predictor and not cfg.explore.enabled:
        raise StageError("nothing to evaluate: predictor=false and explore.enabled=false; enable one of them")
    if cfg.explore.enabled:
        from eval.explore_eval import validate_explore

        validate_explore(cfg.explore)
    if not cfg.predictor:
        out = Path(cfg.out)
        if out.exists() and not out.is_dir():
            raise StageError(f"out={out} is a file; give a directory path")
        return
    if cfg.external and not Path(cfg.external).is_file():
        raise StageError(
            f"external={cfg.external} does not exist; give a JSONL file of "
            '{"instruction", "actions", "category"?} lines'
        )
    if not cfg.external:
        for split in cfg.splits:
            if split not in KNOWN_SPLITS:
                raise StageError(f"splits names unknown split {split!r}; use some of {list(KNOWN_SPLITS)}")
    unknown = set(cfg.baselines) - set(KNOWN_BASELINES)
    if unknown:
        raise StageError(f"baselines names unknown baselines {sorted(unknown)}; use some of {list(KNOWN_BASELINES)}")
    if cfg.decode not in ("greedy", "beam"):
        raise StageError(f"decode={cfg.decode}: use greedy or beam")
    for key in ("beam_size", "batch_size"):
        if cfg[key] < 1:
            raise StageError(f"{key}={cfg[key]}: must be at least 1")
    for key in ("max_examples", "nn_train_examples", "failures_per_split", "confusions"):
        if cfg[key] < 0:
            raise StageError(f"{key}={cfg[key]}: must be zero or positive")
    out = Path(cfg.out)
    if out.exists() and not out.is_dir():
        raise StageError(f"out={out} is a file; give a directory path")


def evaluate(cfg: DictConfig) -> dict[str, Any]:
    metrics: dict[str, Any] = evaluate_predictor_stage(cfg) if cfg.predictor else {}
    if cfg.explore.enabled:
        metrics["exploration"] = evaluate_exploration_stage(cfg)
    return metrics


def evaluate_exploration_stage(cfg: DictConfig) -> dict[str, Any]:
    from eval.explore_eval import evaluate_exploration, plot_exploration, render_exploration
    from runtime.explore.metrics import markdown_tables

    x = cfg.explore
    result = evaluate_exploration(x, progress=cfg.progress)
    out = Path(cfg.out)
    files = {
        "exploration.json": lambda p: atomic_write_json(p, result),
        "exploration.png": lambda p: plot_exploration(result, p, f"RoboEXP exploration, {x.backend} vision"),
        "exploration.md": lambda p: atomic_write_text(p, render_exploration(result, x, "exploration.png")),
    }
    if out.is_dir():  # beside the predictor's files: each file lands whole, in one rename
        with tempfile.TemporaryDirectory(prefix=f".{out.name}.", dir=out.parent) as t:
            tmp = Path(t)
            for name, write in files.items():
                write(tmp / name)
            for name in files:
                os.replace(tmp / name, out / name)
    else:
        with atomic_directory(out) as tmp:
            for name, write in files.items():
                write(tmp / name)
    print(markdown_tables(result))
    print(f"wrote {out} ({', '.join(files)})")
    return {k: v for k, v in result.items() if k != "scenes"}


def evaluate_predictor_stage(cfg: DictConfig) -> dict[str, Any]:
    os.environ.setdefault("HF_HUB_OFFLINE", "1")
    os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
    os.environ.setdefault("TOKENIZERS_PARALLELISM", "false")
    from eval.predictor_eval import evaluate_predictor
    from eval.report import plot_action_confusion, plot_split_bars, render_report, table1

    metrics = evaluate_predictor(cfg)
    raw = metrics.pop("_raw")
    actions = list(metrics_actions(cfg))
    with atomic_directory(cfg.out) as tmp:
        figures = {
            "full-sequence paired accuracy per split": plot_split_bars(metrics, tmp / "splits.png").name,
            "action confusion": plot_action_confusion(raw, actions, tmp / "action_confusion.png").name,
        }
        atomic_write_json(tmp / "metrics.json", metrics)
        atomic_write_text(tmp / "report.md", render_report(metrics, figures))
    print(table1(metrics))
    print(f"wrote {cfg.out} (metrics.json, report.md, {', '.join(figures.values())})")
    return metrics


def metrics_actions(cfg: DictConfig) -> list[str]:
    from train.predictor.configuration_predictor import PredictorConfig

    return PredictorConfig.load(Path(cfg.bundle_dir) / "predictor").actions


def main() -> None:
    run_stage(PROG, "eval", evaluate, validate)


if __name__ == "__main__":
    main()
