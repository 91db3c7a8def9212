"""``beast-render-vision``: render the vision dataset (Hydra stage).

beast-render-vision                                    # 120 scenes at 128 px into artifacts/data/vision
beast-render-vision data.n_scenes=3 data.image_size=64 out_dir=/tmp/vis
"""

from __future__ import annotations

from pathlib import Path

from omegaconf import DictConfig, OmegaConf

import train.vision.config  # noqa: F401  (registers the structured configs)
from sim.stage import StageError, run_stage

PROG = "beast-render-vision"


def validate(cfg: DictConfig) -> None:
    d = cfg.data
    out = Path(cfg.out_dir)
    if out.exists() and not out.is_dir():
        raise StageError(f"out_dir={out} is a file; give a directory path")
    if not d.seeds and d.n_scenes < 1:
        raise StageError(f"data.n_scenes={d.n_scenes}: render at least one scene")
    if not 16 <= d.image_size <= 1024:
        raise StageError(f"data.image_size={d.image_size}: use 16..1024 pixels")
    if not 0.0 <= d.p_open <= 1.0:
        raise StageError(f"data.p_open={d.p_open}: a probability must be between 0 and 1")
    for key in ("goto_views", "held_views", "min_pixels", "inspect_views"):
        if d[key] < 0:
            raise StageError(f"data.{key}={d[key]}: must be zero or positive")
    unknown = set(d.fractions) - {"train", "val", "test"}
    if unknown or any(v < 0 for v in d.fractions.values()) or sum(d.fractions.values()) <= 0:
        raise StageError("data.fractions: give non-negative shares for train, val and test")


def render(cfg: DictConfig) -> dict:
    from train.vision.render_dataset import RenderSettings, VisionDatasetError, render_dataset, summary_table

    d = cfg.data
    seeds = list(d.seeds) or list(range(int(d.first_seed), int(d.first_seed) + int(d.n_scenes)))
    settings = RenderSettings(
        image_size=int(d.image_size),
        goto_views=int(d.goto_views),
        look_around=bool(d.look_around),
        held_views=int(d.held_views),
        p_open=float(d.p_open),
        min_pixels=int(d.min_pixels),
        handle=bool(d.handle),
        wrist_views=bool(d.wrist_views),
        inspect_views=int(d.inspect_views),
    )
    try:
        summary = render_dataset(
            cfg.out_dir, seeds, settings, OmegaConf.to_container(d.fractions), int(d.split_seed), bool(cfg.progress)
        )
    except VisionDatasetError as e:
        raise StageError(str(e)) from e
    print(summary_table(summary))
    print(
        f"wrote {sum(summary['frames'].values())} frames of {len(seeds)} scenes to {cfg.out_dir} in {summary['seconds']}s"
    )
    return summary


def main() -> None:
    run_stage(PROG, "render_vision", render, validate)


if __name__ == "__main__":
    main()
