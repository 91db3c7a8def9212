"""Structured config of ``beast-trajectory`` (conf/trajectory.yaml): a typo in a key fails loudly."""

from __future__ import annotations

from dataclasses import dataclass, field

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from sim.stage import Paths


@dataclass
class TrajectoryConfig:
    data_dir: str = MISSING  # an augment output dir (hf/ + <split>.jsonl); created if missing
    phrases: str = MISSING
    episodes_per_type: int = 20  # kept episodes per mission type
    max_seeds_per_type: int = 60  # scene seeds tried per type before giving up on the count
    seed_start: int = 0
    mission_types: list[str] = field(default_factory=list)  # empty: every type of ONTOLOGY.md
    styles: list[str] = field(default_factory=lambda: ["goal", "high_level", "step_by_step"])
    val_fraction: float = 0.2
    fidelity: str = "fast"
    progress: bool = True
    paths: Paths = field(default_factory=Paths)


ConfigStore.instance().store(name="trajectory_schema", node=TrajectoryConfig)
