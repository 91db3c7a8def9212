"""Structured config of ``beast-train`` (conf/train.yaml): a typo in a key fails loudly."""

from __future__ import annotations

from dataclasses import dataclass, field

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from augment.config import AugmentData
from sim.stage import Paths
from train.predictor.configuration_predictor import PredictorConfig


@dataclass
class PredictorModelConfig(PredictorConfig):
    """conf/model/predictor.yaml: the model's own config plus the class Hydra instantiates."""

    _target_: str = "train.predictor.configuration_predictor.PredictorConfig"


@dataclass
class TrainerConfig:
    epochs: int = 5
    finetune_epochs: int = 5
    batch_size: int = 64
    lr: float = 1e-4
    lr_gamma: float = 0.95
    checkpoint_every_steps: int = 200
    max_train_examples: int = 0
    num_threads: int = 0
    eval_splits: list[str] = field(default_factory=list)
    max_eval_examples: int = 0
    eval_batch_size: int = 256
    debug_kill_after_steps: int = 0


@dataclass
class TrainConfig:
    seed: int = 0
    data_dir: str = MISSING
    out_dir: str = MISSING
    state_dir: str = MISSING
    cache_dir: str = MISSING
    ontology_dir: str = MISSING
    progress: bool = True
    resume: bool = True
    package: bool = True  # copy the trained predictor into the runtime bundle (runtime_dir)
    runtime_dir: str = MISSING
    vision_runtime_dir: str = ""  # packaged vision weights (beast-train-vision) to put into the bundle, if there
    paths: Paths = field(default_factory=Paths)
    data: AugmentData = field(default_factory=AugmentData)  # so that experiment files shared with beast-augment compose
    model: PredictorModelConfig = field(default_factory=PredictorModelConfig)
    trainer: TrainerConfig = field(default_factory=TrainerConfig)


ConfigStore.instance().store(name="train_schema", node=TrainConfig)
