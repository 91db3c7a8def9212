"""Structured config of ``beast-export`` (conf/export.yaml): a typo in a key fails loudly."""

from __future__ import annotations

from dataclasses import dataclass, field

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from sim.stage import Paths


@dataclass
class ExportConfig:
    mode: str = "record"  # record: run missions and write; merge: join the finished chunks of all shards
    out_dir: str = MISSING  # the LeRobot dataset root written at the end
    parts_dir: str = MISSING  # finished chunks (one small LeRobot dataset each) while the export runs
    repo_id: str = "beast-exp/kitchen-missions"
    episodes: int = 24  # total over all shards; episode i runs mission type i % 12
    seed_start: int = 0
    seed_stride: int = 4  # episode i tries scene seeds seed_start + i * seed_stride + (0 .. stride-1)
    mission_types: list[str] = field(default_factory=list)  # empty: every type of ONTOLOGY.md
    shard: int = 0
    num_shards: int = 1
    chunk_episodes: int = 8  # episodes per finished chunk: the unit an interrupted export resumes from
    resume: bool = False  # keep this shard's finished chunks from an interrupted run
    overwrite: bool = False  # replace an existing out_dir / start the chunks over
    keep_parts: bool = False  # keep parts_dir after the merge
    fidelity: str = "fast"
    camera: str = "beast_head"
    camera_size: int = 128
    use_videos: bool = False  # RGB as video (encoded per episode) instead of PNG images in the parquet files
    vcodec: str = "h264"
    fps: int = 5  # nominal: one frame per symbolic step
    base_step_seconds: float = 1.0  # nominal duration of a step, for the base velocity written in `action`
    progress: bool = True
    paths: Paths = field(default_factory=Paths)


ConfigStore.instance().store(name="export_schema", node=ExportConfig)
