"""``beast-export``: record expert missions and write them as a LeRobot dataset (Hydra stage).

beast-export out_dir=/tmp/lerobot episodes=24
beast-export -m out_dir=/tmp/lerobot episodes=240 num_shards=4 shard=0,1,2,3 hydra/launcher=joblib
beast-export mode=merge out_dir=/tmp/lerobot episodes=240 num_shards=4
beast-export out_dir=/tmp/lerobot episodes=24 resume=true

Episode ``i`` (of ``episodes``) runs mission type ``i % len(types)`` on the first scene seed of
``seed_start + i * seed_stride + (0 .. seed_stride-1)`` on which the expert succeeds, so every
episode's seeds are fixed by its index and shards never overlap. Episodes are written in
chunks of ``chunk_episodes``: each chunk is a small LeRobot dataset, written under a temporary
name in ``parts_dir`` and renamed when finalized, so a finished chunk is always whole and an
interrupted run loses at most the chunk it was writing (``resume=true`` keeps the finished
ones). Shard ``K`` of ``M`` records a contiguous block of chunks (one seed range); with one
shard the chunks are merged into ``out_dir`` at the end, with several ``mode=merge`` does it
once all shards are done. The merged dataset is written under a temporary name and renamed,
so nothing at ``out_dir`` ever loads as a dataset unless it is complete.
"""

from __future__ import annotations

import json
import os
import shutil
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

import sim.export_config  # noqa: F401  (registers the structured config)
from sim.files import atomic_write_json
from sim.stage import StageError, run_stage

PROG = "beast-export"
CHUNK = "chunk-{:06d}"
#: settings a resumed or merged export must share with the run that wrote the chunks
SETTINGS = ("episodes", "seed_start", "seed_stride", "mission_types", "chunk_episodes", "camera", "camera_size",
            "use_videos", "vcodec", "fps", "base_step_seconds", "fidelity", "repo_id")  # fmt: skip


@dataclass(frozen=True)
class Chunk:
    index: int
    start: int  # first episode index
    stop: int  # one past the last

    @property
    def name(self) -> str:
        return CHUNK.format(self.index)


def chunks_of(episodes: int, chunk_episodes: int) -> list[Chunk]:
    return [Chunk(i, s, min(s + chunk_episodes, episodes)) for i, s in enumerate(range(0, episodes, chunk_episodes))]


def shard_chunks(chunks: list[Chunk], shard: int, num_shards: int) -> list[Chunk]:
    """A contiguous block of chunks (one seed range) per shard."""
    n = len(chunks)
    lo, hi = shard * n // num_shards, (shard + 1) * n // num_shards
    return chunks[lo:hi]


def seed_range(cfg: DictConfig, chunks: list[Chunk]) -> tuple[int, int]:
    if not chunks:
        return (cfg.seed_start, cfg.seed_start)
    return (cfg.seed_start + chunks[0].start * cfg.seed_stride, cfg.seed_start + chunks[-1].stop * cfg.seed_stride)


def validate(cfg: DictConfig) -> None:
    from sim.missions import MISSION_TYPES

    if cfg.mode not in ("record", "merge"):
        raise StageError(f"mode={cfg.mode}: use record or merge")
    for key in ("episodes", "chunk_episodes", "seed_stride", "num_shards", "camera_size", "fps"):
        if cfg[key] < 1:
            raise StageError(f"{key}={cfg[key]}: must be at least 1")
    if not 0 <= cfg.shard < cfg.num_shards:
        raise StageError(f"shard={cfg.shard}: must be in 0..num_shards-1 (num_shards={cfg.num_shards})")
    if cfg.use_videos and cfg.camera_size % 2:
        raise StageError(f"camera_size={cfg.camera_size}: video needs an even frame size")
    unknown = set(cfg.mission_types) - set(MISSION_TYPES)
    if unknown:
        raise StageError(f"mission_types names unknown types {sorted(unknown)}; use some of {list(MISSION_TYPES)}")
    if cfg.fidelity != "fast":
        raise StageError(f"fidelity={cfg.fidelity}: not available, the physics fidelity is a stub; use fast")
    if cfg.base_step_seconds <= 0:
        raise StageError("base_step_seconds must be positive")
    out = Path(cfg.out_dir)
    if out.exists() and not out.is_dir():
        raise StageError(f"out_dir={out} is a file; give a directory path")
    last_shard = cfg.num_shards == 1 or cfg.mode == "merge"
    if out.exists() and last_shard and not cfg.overwrite:
        raise StageError(f"out_dir={out} already exists; pass overwrite=true to replace it, or choose another out_dir")


def _settings(cfg: DictConfig) -> dict[str, Any]:
    return {k: OmegaConf.to_container(cfg[k]) if OmegaConf.is_config(cfg[k]) else cfg[k] for k in SETTINGS}


def _check_parts(cfg: DictConfig, parts: Path) -> None:
    """The chunks in ``parts`` were written with the same settings (else they cannot be resumed or merged)."""
    path = parts / "export.json"
    if not path.exists():
        return
    old = json.loads(path.read_text())
    diff = {k: (old.get(k), v) for k, v in _settings(cfg).items() if old.get(k) != v}
    if diff:
        k, (a, b) = next(iter(diff.items()))
        raise StageError(f"{parts} holds chunks written with {k}={a}, not {b}; use the same settings or overwrite=true")


def _remove_stale_temps(parts: Path, mine: list[Chunk]) -> None:
    names = {c.name for c in mine}
    for p in parts.glob(".chunk-*"):
        if p.name.split(".tmp")[0].lstrip(".") in names:
            shutil.rmtree(p, ignore_errors=True)


def record_chunk(cfg: DictConfig, world: Any, chunk: Chunk, parts: Path, types: list[str], bar: tqdm) -> dict:
    """Record the chunk's episodes into a temporary dataset, finalize it, rename it into place."""
    from sim.export_lerobot import EpisodeRecorder, ExportError, LeRobotWriter, action_layout, features_for
    from sim.missions import MissionUnavailable, describe, run_expert, sample_mission

    names, _ = action_layout(world)
    feats = features_for(cfg.camera, int(cfg.camera_size), names, bool(cfg.use_videos))
    tmp = parts / f".{chunk.name}.tmp{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    manifest: list[dict[str, Any]] = []
    try:
        writer = LeRobotWriter(tmp, cfg.repo_id, feats, int(cfg.fps), bool(cfg.use_videos), cfg.vcodec)
        for i in range(chunk.start, chunk.stop):
            mission_type = types[i % len(types)]
            recorder = EpisodeRecorder(world, int(cfg.camera_size), cfg.camera, float(cfg.base_step_seconds))
            tried = []
            for seed in range(cfg.seed_start + i * cfg.seed_stride, cfg.seed_start + (i + 1) * cfg.seed_stride):
                tried.append(seed)
                try:
                    mission = sample_mission(world, mission_type, seed)
                except MissionUnavailable:
                    continue
                episode = run_expert(world, mission, recorder)
                if episode.success:
                    break
                recorder.frames = []  # a failed episode is not exported
            else:
                raise StageError(f"episode {i} ({mission_type}): the expert failed on every seed {tried}")
            task = describe(mission)
            recorded = recorder.take(task, {"mission": mission_type, "seed": seed})
            writer.add(recorded)
            manifest.append(
                {
                    "episode": i,
                    "mission": mission_type,
                    "seed": seed,
                    "task": task,
                    "length": len(recorded.frames),
                    "actions": episode.actions,
                }  # fmt: skip
            )
            bar.update(1)
        writer.close()
        atomic_write_json(tmp / "beast_manifest.json", {"chunk": chunk.index, "episodes": manifest})
        os.replace(tmp, parts / chunk.name)
    except ExportError as e:
        shutil.rmtree(tmp, ignore_errors=True)
        raise StageError(str(e)) from e
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return {"chunk": chunk.index, "episodes": len(manifest)}


def merge(cfg: DictConfig) -> dict[str, Any]:
    """Join every finished chunk of ``parts_dir`` into ``out_dir`` (temporary name, then rename)."""
    from sim.export_lerobot import ExportError, merge_datasets

    parts, out = Path(cfg.parts_dir), Path(cfg.out_dir)
    if not parts.is_dir():
        raise StageError(f"parts_dir={parts} does not exist: record the shards first")
    _check_parts(cfg, parts)
    expected = chunks_of(int(cfg.episodes), int(cfg.chunk_episodes))
    missing = [c.index for c in expected if not (parts / c.name).is_dir()]
    if missing:
        raise StageError(
            f"{len(missing)} of {len(expected)} chunks are not finished (first: {CHUNK.format(missing[0])}); "
            "run the missing shards (resume=true keeps finished chunks)"
        )
    tmp = out.with_name(f".{out.name}.merge{os.getpid()}")
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        merge_datasets([parts / c.name for c in expected], tmp, cfg.repo_id)
        episodes = []
        for c in expected:
            episodes += json.loads((parts / c.name / "beast_manifest.json").read_text())["episodes"]
        atomic_write_json(tmp / "beast_manifest.json", {"episodes": episodes, "settings": _settings(cfg)})
        if out.exists():
            old = out.with_name(f".{out.name}.old{os.getpid()}")
            os.replace(out, old)
            shutil.rmtree(old, ignore_errors=True)
        os.replace(tmp, out)
    except ExportError as e:
        shutil.rmtree(tmp, ignore_errors=True)
        raise StageError(str(e)) from e
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if not cfg.keep_parts:
        shutil.rmtree(parts, ignore_errors=True)
    return {"episodes": len(episodes), "frames": sum(e["length"] for e in episodes), "out_dir": str(out)}


def export(cfg: DictConfig, world: Any = None) -> dict[str, Any]:
    """Record this shard's chunks; with one shard (or ``mode=merge``) write ``out_dir``.

    ``world``: a :class:`sim.world.World` to reuse (tests, callers that hold one). Build at most one
    World per process: a second World over the cached env snapshots the first one's changes as
    its "original" model (sim.world), so its resets are not clean.
    """
    t0 = time.perf_counter()
    if cfg.mode == "merge":
        summary = merge(cfg)
        print(f"merged {summary['episodes']} episodes ({summary['frames']} frames) into {cfg.out_dir}")
        return summary
    os.environ.setdefault("MUJOCO_GL", "egl")
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    # lerobot imports torch -> triton, whose bundled LLVM segfaults if loaded after Mesa's EGL has rendered
    import lerobot.datasets.lerobot_dataset  # noqa: F401

    from sim.missions import MISSION_TYPES

    types = list(cfg.mission_types) or list(MISSION_TYPES)
    parts = Path(cfg.parts_dir)
    mine = shard_chunks(chunks_of(int(cfg.episodes), int(cfg.chunk_episodes)), int(cfg.shard), int(cfg.num_shards))
    if cfg.overwrite and parts.exists() and cfg.num_shards == 1:
        shutil.rmtree(parts)
    parts.mkdir(parents=True, exist_ok=True)
    _check_parts(cfg, parts)
    if not (parts / "export.json").exists():
        atomic_write_json(parts / "export.json", _settings(cfg))
    _remove_stale_temps(parts, mine)
    done = [c for c in mine if (parts / c.name).is_dir()]
    if done and not (cfg.resume or cfg.overwrite):
        raise StageError(
            f"{parts} already holds {len(done)} finished chunk(s) of this shard from an earlier run; "
            "pass resume=true to keep them and continue, or overwrite=true to record them again"
        )
    if cfg.overwrite:
        for c in done:
            shutil.rmtree(parts / c.name)
        done = []
    todo = [c for c in mine if c not in done]
    lo, hi = seed_range(cfg, mine)
    n_todo = sum(c.stop - c.start for c in todo)
    print(
        f"shard {cfg.shard}/{cfg.num_shards}: seeds {lo}..{hi - 1}, {len(done)} chunk(s) done, {n_todo} episodes to record"
    )
    if todo:
        from sim.world import World

        own = world is None
        world = world if world is not None else World(seed=int(cfg.seed_start), camera_size=int(cfg.camera_size))
        with tqdm(total=n_todo, desc=PROG, unit="ep", disable=not cfg.progress) as bar:
            try:
                for chunk in todo:
                    record_chunk(cfg, world, chunk, parts, types, bar)
            finally:  # free the GL contexts now, not in noisy destructors at interpreter exit
                for renderer in world._renderers.values() if own else ():
                    renderer.close()
                if own:
                    world._renderers.clear()
    recorded = time.perf_counter() - t0
    summary: dict[str, Any] = {"shard": int(cfg.shard), "episodes_recorded": n_todo, "seconds": round(recorded, 2)}
    if cfg.num_shards == 1:
        summary.update(merge(cfg))
        print(f"wrote {summary['episodes']} episodes ({summary['frames']} frames) to {cfg.out_dir} in {recorded:.1f}s")
    else:
        print(f"shard {cfg.shard} done; run `{PROG} mode=merge` with the same settings after every shard")
    return summary


def main() -> None:
    run_stage(PROG, "export", export, validate)


if __name__ == "__main__":
    main()
