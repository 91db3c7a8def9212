"""``World.base_collides`` calls per second: the floor-plan check that base path planning asks ~50,000
times in a physics mission (docs/BENCHMARKS.md, session 31: where a physics mission's time goes).

    python benchmarks/bench_base_collides.py [--scenes 3] [--poses 20000] [--root CHECKOUT]

Poses are drawn uniformly over the room (seeded), the same ones in every scene and for every
``--root``: run it once per checkout (``--root`` imports ``sim`` from there, e.g. a worktree at an
older commit) to compare, side by side in one run. Prints Markdown: per root, the mean microseconds
per call, and a digest of every answer (equal digests: the same answers).
"""

from __future__ import annotations

import argparse
import hashlib
import os
import subprocess
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
ROOT = Path(__file__).resolve().parent.parent


def measure(scenes: int, n: int) -> tuple[float, str]:
    import math

    import numpy as np

    from sim.world import World

    world = World(0, fidelity="fast")
    half = world.cfg["room"]["half_size"]
    rng = np.random.default_rng(0)
    xy = rng.uniform(-half, half, (n, 2))
    poses = [(float(x), float(y), float(t)) for (x, y), t in zip(xy, rng.uniform(-math.pi, math.pi, n), strict=True)]
    digest, spent = hashlib.sha256(), 0.0
    for seed in range(scenes):
        world.reset(seed)
        t0 = time.perf_counter()
        got = [world.base_collides(*q) for q in poses]
        spent += time.perf_counter() - t0
        digest.update(repr(got).encode())
    return spent / (scenes * n) * 1e6, digest.hexdigest()[:16]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=3)
    ap.add_argument("--poses", type=int, default=20000)
    ap.add_argument("--root", action="append", help="a checkout to import sim from (repeatable; default: this one)")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        us, digest = measure(args.scenes, args.poses)
        print(f"{us:.1f} {digest}")
        return
    print("| checkout | commit | us per call | answers (digest) |\n|---|---|---:|---|")
    for root in args.root or [str(ROOT)]:
        if not (Path(root) / "sim" / "world.py").is_file():
            sys.exit(f"bench_base_collides: error: {root} is not a checkout (no sim/world.py)")
        env = {**os.environ, "PYTHONPATH": str(Path(root).resolve())}
        cmd = [sys.executable, __file__, "--child", "--scenes", str(args.scenes), "--poses", str(args.poses)]
        out = subprocess.run(cmd, env=env, capture_output=True, text=True, cwd=root)
        if out.returncode:
            sys.exit(f"bench_base_collides: error: {root}: {out.stderr.strip().splitlines()[-1]}")
        us, digest = out.stdout.split()[-2:]
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, capture_output=True, text=True)
        print(f"| {root} | {rev.stdout.strip()} | {us} | {digest} |")


if __name__ == "__main__":
    main()
