"""``beast-train``: train the action predictor (Hydra stage).

    beast-train                                   # the paper's recipe on artifacts/data
    beast-train data_dir=/tmp/data out_dir=/tmp/predictor trainer.epochs=2
    beast-train experiment=predictor_tiny
    beast-train -m seed=1,2 'out_dir=/tmp/predictor_${seed}' hydra/launcher=joblib

Rerunning a killed command resumes it from ``state_dir``.
"""

from __future__ import annotations

import os
from pathlib import Path

from omegaconf import DictConfig

import train.config  # noqa: F401  (registers the structured config)
from sim.stage import StageError, run_stage

PROG = "beast-train"
SPLITS = ("unsure", "none", "navigation", "compound", "complex", "combinations", "heldout")


def validate(cfg: DictConfig) -> None:
    """Input checks that need the composed config (types are checked by the schema)."""
    data = Path(cfg.data_dir)
    if not (data / "train.jsonl").is_file():
        raise StageError(f"data_dir={data} has no train.jsonl; generate the data first (beast-augment out_dir={data})")
    for split in cfg.trainer.eval_splits:
        if split not in SPLITS:
            raise StageError(f"trainer.eval_splits names unknown split {split!r}; use some of {list(SPLITS)}")
        if not (data / f"{split}.jsonl").is_file():
            raise StageError(f"trainer.eval_splits: {data / (split + '.jsonl')} does not exist")
    runtime = Path(cfg.runtime_dir)
    if cfg.package and runtime.exists() and not runtime.is_dir():
        raise StageError(f"runtime_dir={runtime} is a file; give a directory path (or package=false)")
    out = Path(cfg.out_dir)
    if out.exists() and not out.is_dir():
        raise StageError(f"out_dir={out} is a file; give a directory path")
    tr, m = cfg.trainer, cfg.model
    for key in ("epochs", "batch_size", "eval_batch_size"):
        if tr[key] < 1:
            raise StageError(f"trainer.{key}={tr[key]}: must be at least 1")
    for key in (
        "finetune_epochs",
        "checkpoint_every_steps",
        "max_train_examples",
        "max_eval_examples",
        "num_threads",
        "debug_kill_after_steps",
    ):
        if tr[key] < 0:
            raise StageError(f"trainer.{key}={tr[key]}: must be zero or positive")
    if not tr.lr > 0:
        raise StageError(f"trainer.lr={tr.lr}: must be positive")
    if not 0 < tr.lr_gamma <= 1:
        raise StageError(f"trainer.lr_gamma={tr.lr_gamma}: must be in (0, 1]")
    if m.d_model % m.n_heads:
        raise StageError(f"model.d_model={m.d_model} must be divisible by model.n_heads={m.n_heads}")
    for key in (
        "d_model",
        "n_heads",
        "n_encoder_layers",
        "n_decoder_layers",
        "dim_feedforward",
        "max_steps",
        "encoder_max_length",
    ):
        if m[key] < 1:
            raise StageError(f"model.{key}={m[key]}: must be at least 1")
    if not 0 <= m.dropout < 1:
        raise StageError(f"model.dropout={m.dropout}: must be in [0, 1)")
    if not 0 <= m.confidence_threshold <= 1:
        raise StageError(f"model.confidence_threshold={m.confidence_threshold}: must be in [0, 1]")
    if m.encoder_path and not Path(m.encoder_path).is_dir():
        raise StageError(f"model.encoder_path={m.encoder_path} is not a directory")


def train(cfg: DictConfig) -> dict:
    os.environ.setdefault("HF_HUB_OFFLINE", "1")  # nothing may download
    os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
    os.environ.setdefault("TOKENIZERS_PARALLELISM", "false")
    from train.bundle import package_bundle
    from train.predictor.training import train_predictor

    metrics = train_predictor(cfg)
    if cfg.package:
        package_bundle(cfg.out_dir, cfg.runtime_dir, cfg.ontology_dir, vision_dir=cfg.vision_runtime_dir)
        print(f"packaged the runtime bundle at {cfg.runtime_dir} (beast parse loads it)")
    return metrics


def main() -> None:
    run_stage(PROG, "train", train, validate)


if __name__ == "__main__":
    main()
