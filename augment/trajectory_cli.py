"""``beast-trajectory``: run expert missions and add the trajectory splits to a data dir (Hydra stage).

beast-trajectory                                   # 20 kept episodes per mission type, artifacts/data
beast-trajectory data_dir=/tmp/data episodes_per_type=5 progress=false
beast-trajectory mission_types=[heat_deliver,find_hidden] seed_start=1000
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Any

from omegaconf import DictConfig
from tqdm import tqdm

import augment.trajectory_config  # noqa: F401  (registers the structured config)
from augment.trajectory import (
    STYLES,
    InstructionWriter,
    TrajectoryError,
    episode_rows,
    load_phrases,
    split_rows,
    summarise,
    write_trajectory_splits,
)
from sim.stage import StageError, run_stage

PROG = "beast-trajectory"


def validate(cfg: DictConfig) -> None:
    from sim.missions import MISSION_TYPES

    out = Path(cfg.data_dir)
    if out.exists() and not out.is_dir():
        raise StageError(f"data_dir={out} is a file; give a directory (it is created if missing)")
    unknown = set(cfg.mission_types) - set(MISSION_TYPES)
    if unknown:
        raise StageError(f"mission_types names unknown types {sorted(unknown)}; use some of {list(MISSION_TYPES)}")
    bad = set(cfg.styles) - set(STYLES)
    if bad or not cfg.styles:
        raise StageError(f"styles must be a non-empty subset of {list(STYLES)}, got {list(cfg.styles)}")
    if cfg.episodes_per_type < 1:
        raise StageError(f"episodes_per_type={cfg.episodes_per_type}: must be at least 1")
    if cfg.max_seeds_per_type < cfg.episodes_per_type:
        raise StageError("max_seeds_per_type must be at least episodes_per_type")
    if not 0.0 <= cfg.val_fraction < 1.0:
        raise StageError(f"val_fraction={cfg.val_fraction}: must be in [0, 1)")
    if cfg.fidelity != "fast":
        raise StageError(f"fidelity={cfg.fidelity}: only 'fast' runs missions; physics fidelity is a stub")
    if cfg.seed_start < 0:
        raise StageError("seed_start must be zero or positive")


def collect_episodes(
    mission_types: list[str], episodes_per_type: int, seed_start: int, max_seeds: int, progress: bool = True
) -> tuple[list[Any], dict[str, dict[str, int]]]:
    """Run the expert over consecutive scene seeds per type until ``episodes_per_type`` are kept."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    from sim.missions import MissionUnavailable, run_expert, sample_mission
    from sim.world import World

    world = World(seed=seed_start)
    kept: list[Any] = []
    counts: dict[str, dict[str, int]] = {}
    total = len(mission_types) * episodes_per_type
    with tqdm(total=total, desc=PROG, unit="ep", disable=not progress, leave=False) as bar:
        for mt in mission_types:
            c = counts.setdefault(mt, {"kept": 0, "failed": 0, "unavailable": 0})
            for seed in range(seed_start, seed_start + max_seeds):
                if c["kept"] >= episodes_per_type:
                    break
                try:
                    mission = sample_mission(world, mt, seed)
                except MissionUnavailable:
                    c["unavailable"] += 1
                    continue
                episode = run_expert(world, mission)
                if episode.success:
                    kept.append(episode)
                    c["kept"] += 1
                    bar.update(1)
                else:
                    c["failed"] += 1
    return kept, counts


def trajectory(cfg: DictConfig) -> dict[str, Any]:
    from sim.missions import MISSION_TYPES
    from sim.ontology import default_ontology

    t0 = time.perf_counter()
    types = list(cfg.mission_types) or list(MISSION_TYPES)
    try:
        writer = InstructionWriter(default_ontology(), load_phrases(cfg.phrases))
        episodes, counts = collect_episodes(
            types, int(cfg.episodes_per_type), int(cfg.seed_start), int(cfg.max_seeds_per_type), bool(cfg.progress)
        )
        short = {mt: c["kept"] for mt, c in counts.items() if c["kept"] < cfg.episodes_per_type}
        if short:
            raise StageError(f"the expert kept too few episodes within max_seeds_per_type: {short}")
        rows = [row for ep in episodes for row in episode_rows(writer, ep, tuple(cfg.styles))]
        splits = split_rows(rows, float(cfg.val_fraction))
        write_trajectory_splits(cfg.data_dir, splits)
    except TrajectoryError as e:
        raise StageError(str(e)) from e
    summary = summarise(splits)
    summary["missions"] = counts
    print("| split | rows | scenes | mean len |")
    print("|---|---|---|---|")
    for split in ("trajectory_train", "trajectory_val"):
        s = summary[split]
        print(f"| {split} | {s['n']} | {s['scenes']} | {s['mean_length']:.2f} |")
    print(f"wrote {len(rows)} rows from {len(episodes)} episodes to {cfg.data_dir} in {time.perf_counter() - t0:.1f}s")
    return summary


def main() -> None:
    run_stage(PROG, "trajectory", trajectory, validate)


if __name__ == "__main__":
    main()
