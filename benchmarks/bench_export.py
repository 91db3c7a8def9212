"""Trajectory and LeRobot export throughput (fast fidelity), bytes per episode, expert success per type.

python benchmarks/bench_export.py                       # 20 seeds per mission type, 12 exported episodes
python benchmarks/bench_export.py --seeds 5 --episodes 6 --camera-size 64

Prints a Markdown table. The physics fidelity is a stub (sim.skills), so it gets no number.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("HF_DATASETS_OFFLINE", "1")

import lerobot.datasets.lerobot_dataset  # noqa: E402, F401  (before any render: see sim.export_lerobot)
from hydra import compose, initialize_config_dir  # noqa: E402

import sim.export_config  # noqa: E402, F401
from sim.stage import CONF_DIR  # noqa: E402


def dir_bytes(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20, help="scene seeds per mission type for the success rate")
    ap.add_argument("--episodes", type=int, default=12, help="episodes per LeRobot export")
    ap.add_argument("--camera-size", type=int, default=128)
    args = ap.parse_args()

    from sim.export_cli import export
    from sim.missions import MISSION_TYPES, MissionUnavailable, run_expert, sample_mission
    from sim.world import World

    world = World(seed=0, camera_size=args.camera_size)
    rows, total_eps, t0, steps = [], 0, time.perf_counter(), 0
    for mt in MISSION_TYPES:
        ok = fail = unavailable = 0
        for seed in range(args.seeds):
            try:
                ep = run_expert(world, sample_mission(world, mt, seed))
            except MissionUnavailable:
                unavailable += 1
                continue
            ok += ep.success
            fail += not ep.success
            steps += len(ep.steps)
        total_eps += ok + fail
        rows.append((mt, ok, ok + fail, unavailable))
    plan_s = time.perf_counter() - t0

    sizes, rates = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for video in (False, True):
            out = Path(tmp) / f"ds_{int(video)}"
            with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
                cfg = compose(
                    "export",
                    [f"out_dir={out}", f"episodes={args.episodes}", f"camera_size={args.camera_size}",
                     f"use_videos={str(video).lower()}", "progress=false", f"chunk_episodes={args.episodes}"],
                )  # fmt: skip
            t = time.perf_counter()
            export(cfg, world)
            rates[video] = args.episodes / (time.perf_counter() - t) * 60
            sizes[video] = dir_bytes(out) / args.episodes

    print(f"| metric ({args.camera_size} px, 2-core CPU) | value |")
    print("|---|---|")
    print(
        f"| expert episodes/min, fast, no recording ({total_eps} episodes, {steps} steps) | {total_eps / plan_s * 60:.0f} |"
    )
    print(f"| export episodes/min, fast, images | {rates[False]:.1f} |")
    print(f"| export episodes/min, fast, video (h264) | {rates[True]:.1f} |")
    print("| episodes/min, physics | not available: physics fidelity is a stub |")
    print(f"| bytes/episode, images | {sizes[False]:,.0f} |")
    print(f"| bytes/episode, video | {sizes[True]:,.0f} |")
    print()
    print("| mission type | expert success | unavailable seeds |")
    print("|---|---|---|")
    for mt, ok, n, unavailable in rows:
        print(f"| {mt} | {ok}/{n} ({100 * ok / max(n, 1):.0f}%) | {unavailable} |")


if __name__ == "__main__":
    main()
