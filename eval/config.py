"""Structured config of ``beast-eval`` (conf/eval.yaml)."""

from __future__ import annotations

from dataclasses import dataclass, field

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from sim.stage import Paths


@dataclass
class ExploreEvalConfig:
    enabled: bool = False
    suites: list[str] = field(default_factory=list)
    size: int = 4
    seed: int = 7000
    methods: list[str] = field(default_factory=list)
    backend: str = "oracle"
    vision_dir: str = MISSING
    llm_url: str = ""


@dataclass
class EvalConfig:
    predictor: bool = True
    seed: int = 0
    bundle_dir: str = MISSING
    data_dir: str = MISSING
    external: str = ""
    out: str = MISSING
    splits: list[str] = field(default_factory=list)
    max_examples: int = 0
    decode: str = "greedy"
    beam_size: int = 4
    baselines: list[str] = field(default_factory=list)
    nn_train_examples: int = 0
    failures_per_split: int = 20
    confusions: int = 15
    batch_size: int = 256
    cache_dir: str = MISSING
    paper_table: str = MISSING
    progress: bool = True
    explore: ExploreEvalConfig = field(default_factory=ExploreEvalConfig)
    paths: Paths = field(default_factory=Paths)


ConfigStore.instance().store(name="eval_schema", node=EvalConfig)
