"""RoboEXP exploration over the seeded scene suites, the explorer beside the naive baseline.

    python benchmarks/bench_explore.py [--size 4] [--seed 7000] [--suites drawers,doors,...] [--json out.json]

Oracle vision (ground-truth segmentation). For each suite (drawers, doors, drawers and doors,
recursive covering, obstruction, intervention) it prints a Markdown table: success (final ACSG
equals the ground truth), object recovery, state recovery, unexplored space, median graph edit
distance and interactions per minimum, for the commonsense explorer and the naive baseline
(opens and lifts everything, verifies nothing). Defaults come from conf/explore/default.yaml.
"""

from __future__ import annotations

import argparse
import logging
import os
import platform
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
logging.getLogger("robosuite_logs").disabled = True

from runtime.explore.explorer import load_explore_config  # noqa: E402
from runtime.explore.metrics import evaluate, markdown_tables  # noqa: E402


def main() -> None:
    cfg = load_explore_config()
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--size", type=int, default=int(cfg["suites"]["size"]), help="scenes per suite")
    p.add_argument("--seed", type=int, default=int(cfg["suites"]["seed"]))
    p.add_argument("--suites", default=",".join(cfg["suites"]["names"]))
    p.add_argument("--methods", default="commonsense,naive")
    p.add_argument("--json", type=Path, default=None, help="also write every scene's row here")
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--backend", choices=["oracle", "maskrcnn"], default=cfg["vision"]["backend"])
    p.add_argument("--vision-dir", default=cfg["vision"]["checkpoint_dir"], help="maskrcnn: packaged weights")
    a = p.parse_args()
    cfg = load_explore_config(overrides={"vision": {"backend": a.backend, "checkpoint_dir": a.vision_dir}})
    if a.backend == "maskrcnn":
        import torch  # noqa: F401  (before MuJoCo renders with EGL: the other order segfaults here)
    from sim.world import World

    t0 = time.perf_counter()
    world = World(0)
    build = time.perf_counter() - t0
    log = None if a.quiet else (lambda m: print(f"  {m}", file=sys.stderr, flush=True))
    result = evaluate(world, a.suites.split(","), a.size, a.seed, tuple(a.methods.split(",")), cfg, log)
    total = time.perf_counter() - t0
    print(f"## RoboEXP exploration, {a.backend} vision ({a.size} scenes per suite, seeds from {a.seed})\n")
    print(
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores; world build {build:.1f} s, "
        f"total {total:.0f} s\n"
    )
    print(markdown_tables(result))
    if a.json is not None:
        from sim.files import atomic_write_json

        atomic_write_json(a.json, result)


if __name__ == "__main__":
    main()
