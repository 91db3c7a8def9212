"""``beast-pipeline``: every stage in order (DESIGN.md), each as its own process.

Stages: ``augment`` (beast-augment), ``train`` (beast-train, which also packages the runtime
bundle), ``eval`` (beast-eval). Each gets the overrides listed under its name in
conf/pipeline.yaml (or on the command line, ``'train=["trainer.epochs=1"]'``). The pipeline
stops at the first stage that fails and prints the wall time of each. It lives in ``eval``
because only ``eval`` may import every other package.
"""

from __future__ import annotations

import subprocess
import sys
import time
from dataclasses import dataclass, field

from hydra.core.config_store import ConfigStore
from omegaconf import DictConfig

from sim.stage import Paths, StageError, run_stage

STAGE_MODULES = {"augment": "augment.cli", "train": "train.cli", "eval": "eval.cli"}


@dataclass
class PipelineConfig:
    stages: list[str] = field(default_factory=lambda: ["augment", "train", "eval"])
    augment: list[str] = field(default_factory=list)
    train: list[str] = field(default_factory=list)
    eval: list[str] = field(default_factory=list)
    paths: Paths = field(default_factory=Paths)


ConfigStore.instance().store(name="pipeline_schema", node=PipelineConfig)


def validate(cfg: DictConfig) -> None:
    unknown = [s for s in cfg.stages if s not in STAGE_MODULES]
    if unknown:
        raise StageError(f"stages names unknown stages {unknown}; use some of {list(STAGE_MODULES)}")
    if not cfg.stages:
        raise StageError("stages is empty: name at least one of " + ", ".join(STAGE_MODULES))


def run_pipeline(cfg: DictConfig) -> dict[str, float]:
    times: dict[str, float] = {}
    for stage in cfg.stages:
        cmd = [sys.executable, "-m", STAGE_MODULES[stage], *cfg[stage]]
        print(f"== beast-pipeline: {stage}: {' '.join(cmd[1:])}", flush=True)
        t0 = time.perf_counter()
        rc = subprocess.call(cmd)
        times[stage] = time.perf_counter() - t0
        if rc != 0:
            raise StageError(f"stage {stage} failed (exit code {rc}); the stages before it finished")
    print("== beast-pipeline: wall time per stage: " + ", ".join(f"{s} {t:.0f}s" for s, t in times.items()))
    return times


def main() -> None:
    run_stage("beast-pipeline", "pipeline", run_pipeline, validate)


if __name__ == "__main__":
    main()
