"""``beast-train-vision``: train the vision model (Hydra stage).

    beast-train-vision                                     # CPU default on artifacts/data/vision
    beast-train-vision data_dir=/tmp/vis out_dir=/tmp/vision trainer.steps=20
    beast-train-vision experiment=vision_gpu

Rerunning a stopped command resumes it from ``state_dir``.
"""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig

import train.vision.config  # noqa: F401  (registers the structured configs)
from sim.stage import StageError, run_stage
from train.vision.config import PACKAGE_DTYPES

PROG = "beast-train-vision"


def validate(cfg: DictConfig) -> None:
    if not (Path(cfg.data_dir) / "index.json").is_file():
        raise StageError(
            f"data_dir={cfg.data_dir} has no index.json; render the data first (beast-render-vision out_dir={cfg.data_dir})"
        )
    for key in ("out_dir", "state_dir", "runtime_dir"):
        p = Path(cfg[key])
        if p.exists() and not p.is_dir():
            raise StageError(f"{key}={p} is a file; give a directory path")
    if cfg.package_dtype not in PACKAGE_DTYPES:
        raise StageError(f"package_dtype={cfg.package_dtype}: use {' or '.join(PACKAGE_DTYPES)}")
    tr = cfg.trainer
    for key in ("steps", "batch_size", "checkpoint_every_steps", "log_every_steps"):
        if tr[key] < 1:
            raise StageError(f"trainer.{key}={tr[key]}: must be at least 1")
    for key in ("warmup_steps", "max_train_frames", "min_pixels", "num_threads", "debug_stop_after_steps"):
        if tr[key] < 0:
            raise StageError(f"trainer.{key}={tr[key]}: must be zero or positive")
    if not tr.lr > 0:
        raise StageError(f"trainer.lr={tr.lr}: must be positive")
    m = cfg.model
    if m.backbone not in ("mobilenet_v3_large", "resnet50"):
        raise StageError(f"model.backbone={m.backbone}: use mobilenet_v3_large or resnet50")
    if not 0 <= m.score_threshold <= 1 or not 0 <= m.eval_score_threshold <= 1:
        raise StageError("model.score_threshold and model.eval_score_threshold must be in [0, 1]")


def train(cfg: DictConfig) -> dict:
    from train.vision.training import package_vision, train_vision

    metrics = train_vision(cfg)
    state = "finished" if metrics["finished"] else "stopped early (rerun the same command to continue)"
    print(
        f"vision model: {metrics['steps']}/{metrics['steps_planned']} steps, {state}; final loss {metrics['final_loss']}"
    )
    print(f"wrote {cfg.out_dir} (model.safetensors, config.json, metrics.json)")
    if cfg.package:
        package_vision(cfg.out_dir, cfg.runtime_dir, dtype=cfg.package_dtype)
        print(f"packaged the vision weights ({cfg.package_dtype}) at {cfg.runtime_dir} (runtime grounding loads them)")
        if cfg.bundle_dir and (Path(cfg.bundle_dir) / "manifest.json").is_file():
            from train.bundle import add_vision

            add_vision(cfg.bundle_dir, cfg.runtime_dir)
            print(f"added them to the runtime bundle at {cfg.bundle_dir} (vision/)")
    return metrics


def main() -> None:
    run_stage(PROG, "train_vision", train, validate)


if __name__ == "__main__":
    main()
