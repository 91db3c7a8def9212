"""Structured config of ``beast-augment`` (conf/augment.yaml): a typo in a key fails loudly."""

from __future__ import annotations

from dataclasses import dataclass, field

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from sim.stage import Paths


@dataclass
class CategoryMix:
    """How many examples of each category a mixed split holds."""

    complex: int = 0
    combinations: int = 0
    compound: int = 0
    none: int = 0
    navigation: int = 0
    unsure: int = 0


@dataclass
class Sizes:
    train: CategoryMix = field(default_factory=CategoryMix)
    unsure: int = 150
    none: int = 725
    navigation: int = 725
    compound: int = 2450
    complex: int = 18450
    combinations: int = 5850
    heldout: CategoryMix = field(default_factory=CategoryMix)


@dataclass
class AsrConfig:
    fraction: float = 0.08
    splits: list[str] = field(default_factory=lambda: ["train"])
    p_confusion: float = 0.6
    p_drop: float = 0.3
    p_disfluency: float = 0.4


@dataclass
class HeldoutConfig:
    synonyms_last: bool = True
    intros: list[str] = field(default_factory=list)
    endings: list[str] = field(default_factory=list)
    patterns: list[str] = field(default_factory=list)
    min_heldout_elements: int = 1


@dataclass
class AugmentData:
    sizes: Sizes = field(default_factory=Sizes)
    p_intro: float = 0.45
    p_ending: float = 0.3
    p_colour: float = 0.3
    p_size: float = 0.12
    p_object_relative: float = 0.15
    p_robot_relative: float = 0.08
    p_determiner_other: float = 0.15
    p_split_particle: float = 0.3
    p_pronoun_back_reference: float = 0.35
    p_correction: float = 0.18
    max_attempts_per_example: int = 40
    asr: AsrConfig = field(default_factory=AsrConfig)
    heldout: HeldoutConfig = field(default_factory=HeldoutConfig)


@dataclass
class AugmentConfig:
    seed: int = 0
    out_dir: str = MISSING
    ontology_dir: str = MISSING
    templates: str = MISSING
    progress: bool = True
    paths: Paths = field(default_factory=Paths)
    data: AugmentData = field(default_factory=AugmentData)


ConfigStore.instance().store(name="augment_schema", node=AugmentConfig)
