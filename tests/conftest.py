"""Shared fixtures: the real configs composed with hydra.compose and shrunk, not test configs."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

# lerobot pulls in torch/triton; importing that after Mesa's EGL has rendered crashes the
# process (an LLVM clash), so it is imported before any test renders
import lerobot.datasets.lerobot_dataset  # noqa: F401
import pytest
import torch
import torchvision.models.detection  # noqa: F401  (the same holds for torchvision)
from hydra import compose, initialize_config_dir

import augment.config  # noqa: F401  (registers the structured config)
from sim.stage import CONF_DIR

ROOT = Path(__file__).resolve().parent.parent
os.environ.setdefault("MUJOCO_GL", "egl")  # headless rendering (Mesa's software EGL)
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("HF_DATASETS_OFFLINE", "1")
os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
# `make test` runs two pytest-xdist workers: each gets its share of the cores for torch, OpenMP and
# Mesa's llvmpipe renderer (also in the commands the tests start), not a 2-core machine's two each
THREADS = max(1, (os.cpu_count() or 1) // int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1")))
for _var in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "LP_NUM_THREADS"):
    os.environ.setdefault(_var, str(THREADS))
torch.set_num_threads(THREADS)


def compose_config(name: str, overrides: list[str] | None = None):
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        return compose(name, overrides=overrides or [])


def run_cli(args: list[str], cwd: Path, env: dict[str, str] | None = None) -> subprocess.CompletedProcess:
    """Run a console script the way a user does (``python -m <module>`` of the entry point)."""
    full_env = {**os.environ, **(env or {})}
    return subprocess.run([sys.executable, *args], cwd=cwd, env=full_env, capture_output=True, text=True, timeout=600)


@pytest.fixture(scope="session")
def small_data(tmp_path_factory) -> Path:
    """The small experiment's datasets, generated once per test session by the real stage."""
    from augment.cli import augment

    out = tmp_path_factory.mktemp("data") / "small"
    cfg = compose_config("augment", ["experiment=small", f"out_dir={out}", "progress=false", "seed=7"])
    augment(cfg)
    return out


@pytest.fixture(scope="session")
def tiny_bundle(small_data, tmp_path_factory) -> Path:
    """A runtime bundle from a short real training run (beast-train packages it)."""
    root = tmp_path_factory.mktemp("bundle")
    res = run_cli(
        [
            "-m",
            "train.cli",
            f"data_dir={small_data}",
            f"out_dir={root / 'pred'}",
            f"runtime_dir={root / 'runtime'}",
            f"cache_dir={root / 'cache'}",
            "progress=false",
            "trainer.epochs=3",
            "trainer.finetune_epochs=1",
            "trainer.lr=1e-3",
            "trainer.max_train_examples=400",
            "trainer.eval_splits=[compound]",
            "trainer.max_eval_examples=20",
            f"trainer.num_threads={THREADS}",
        ],
        cwd=root,
        env={"BEAST_ARTIFACTS": str(root / "artifacts")},
    )
    assert res.returncode == 0, res.stderr[-3000:]
    return root / "runtime"
