"""Structured configs of ``beast-render-vision`` and ``beast-train-vision``: a typo in a key fails loudly."""

from __future__ import annotations

from dataclasses import dataclass, field

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from sim.stage import Paths
from train.vision.configuration_maskrcnn import MaskRCNNConfig


@dataclass
class RenderVisionData:
    seeds: list[int] = field(default_factory=list)  # explicit scene seeds; empty: first_seed .. + n_scenes
    first_seed: int = 0
    n_scenes: int = 120
    image_size: int = 128
    goto_views: int = 4
    wrist_views: bool = True
    inspect_views: int = 2
    look_around: bool = True
    held_views: int = 1
    p_open: float = 0.5
    min_pixels: int = 4
    handle: bool = True
    split_seed: int = 0
    fractions: dict[str, float] = field(default_factory=lambda: {"train": 0.8, "val": 0.1, "test": 0.1})


@dataclass
class RenderVisionConfig:
    out_dir: str = MISSING
    progress: bool = True
    paths: Paths = field(default_factory=Paths)
    data: RenderVisionData = field(default_factory=RenderVisionData)


@dataclass
class MaskRCNNModelConfig(MaskRCNNConfig):
    """conf/model/maskrcnn.yaml: the model's own config plus the class Hydra instantiates."""

    _target_: str = "train.vision.configuration_maskrcnn.MaskRCNNConfig"


@dataclass
class AugmentSettings:
    hflip: float = 0.5
    brightness: float = 0.2


@dataclass
class VisionTrainerConfig:
    steps: int = 400
    batch_size: int = 4
    lr: float = 1e-3
    weight_decay: float = 1e-4
    warmup_steps: int = 50
    grad_clip: float = 10.0
    checkpoint_every_steps: int = 50
    log_every_steps: int = 10
    max_train_frames: int = 0  # 0 = all
    min_pixels: int = 4  # smaller instances are not training targets
    repeat_factor_threshold: float = 0.0  # > 0: LVIS repeat-factor sampling of frames with rare classes
    num_threads: int = 0
    device: str = "cpu"
    max_minutes: float = 0.0  # > 0: checkpoint and stop after this long (rerun to continue)
    debug_stop_after_steps: int = 0  # tests: stop (as if interrupted) after this many steps of this run
    augment: AugmentSettings = field(default_factory=AugmentSettings)


PACKAGE_DTYPES = ("float32", "float16")  # how package_vision may store the weights


@dataclass
class TrainVisionConfig:
    seed: int = 0
    data_dir: str = MISSING
    out_dir: str = MISSING
    state_dir: str = MISSING
    runtime_dir: str = MISSING
    bundle_dir: str = ""  # the runtime bundle (beast-train) that also gets the weights, when it exists
    package: bool = True
    package_dtype: str = "float32"  # float16: half the size (weights kept in a repository), loaded as float32
    progress: bool = True
    resume: bool = True
    init_from: str = ""
    paths: Paths = field(default_factory=Paths)
    model: MaskRCNNModelConfig = field(default_factory=MaskRCNNModelConfig)
    trainer: VisionTrainerConfig = field(default_factory=VisionTrainerConfig)


ConfigStore.instance().store(name="render_vision_schema", node=RenderVisionConfig)
ConfigStore.instance().store(name="train_vision_schema", node=TrainVisionConfig)
