"""Physics-fidelity goto to every fixture of seeded scenes: success and why the base stopped.

    python benchmarks/bench_goto.py [--scenes 8] [--first-seed 0] [--set physics.base.unstick=0]

One ``World`` drives, in each scene, to every fixture in name order (each goto starts where the
last one stopped, as in a mission), and prints the failures with their messages (the base's
reason: out of control steps, no progress at a waypoint, no way over the floor plan), then the
success count and the mean wall time and control steps per goto. Prints Markdown.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_physics import add_overrides, scene_config  # noqa: E402

from sim.world import World  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=8)
    ap.add_argument("--first-seed", type=int, default=0)
    add_overrides(ap, "physics.base.unstick=0")
    args = ap.parse_args()
    cfg = scene_config(ap, args)
    world = World(args.first_seed, fidelity="physics", config=cfg)
    motion = world.skills["goto"].motion
    ok = tried = steps = 0
    secs = 0.0
    failures = []
    t0 = time.perf_counter()
    for seed in range(args.first_seed, args.first_seed + args.scenes):
        world.reset(seed)
        for fixture in sorted(world.env.fixtures):
            s0 = motion.steps
            r = world.execute([("goto", fixture)])[0]
            tried += 1
            ok += r.success
            secs += r.seconds
            steps += motion.steps - s0
            if not r.success:
                failures.append(f"- seed {seed}, goto {fixture}: {r.status}: {r.message}")
        print(f"seed {seed}: {ok}/{tried} so far", file=sys.stderr, flush=True)
    print(
        f"Physics goto to every fixture, {args.scenes} scenes (seeds {args.first_seed}.."
        f"{args.first_seed + args.scenes - 1}), {time.perf_counter() - t0:.0f} s in all"
        + (f", overrides {' '.join(args.set)}" if args.set else "")
        + "\n"
    )
    print("| gotos | success | rate | wall s (mean) | control steps (mean) |")
    print("|---|---|---|---|---|")
    print(
        f"| {tried} | {ok} | {100 * ok / max(tried, 1):.1f}% | {secs / max(tried, 1):.2f} | {steps / max(tried, 1):.0f} |"
    )
    if failures:
        print("\nFailures:\n")
        print("\n".join(failures))


if __name__ == "__main__":
    main()
