"""Open and close one fixture in physics fidelity over seeded scenes, one fresh ``World`` per seed.

    python benchmarks/bench_doors.py --fixture cabinet --seeds 0 1 2 3 4

Prints one line per action (seed, action, status, message) and the counts at the end. A fresh
world per seed, because physics is not bit-reproducible across ``World.reset`` (see BENCHMARKS.md).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fixture", default="cabinet", help="an openable fixture of ONTOLOGY.md (default: cabinet)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    args = ap.parse_args()
    from sim.ontology import default_ontology
    from sim.world import World

    openable = default_ontology().group("openable")
    if args.fixture not in openable:
        ap.error(f"--fixture {args.fixture!r} is not openable; use one of {', '.join(openable)}")
    counts: dict[str, list[int]] = {"open": [0, 0], "close": [0, 0]}
    t0 = time.perf_counter()
    for seed in args.seeds:
        w = World(seed, fidelity="physics")
        for action in ("goto", "open", "close"):
            r = w.execute([(action, args.fixture)])[0]
            print(f"seed {seed} {action} {args.fixture}: {r.status} ({r.message})", flush=True)
            if action in counts:
                counts[action][0] += r.success
                counts[action][1] += 1
            if not r.success:
                break
    took = time.perf_counter() - t0
    print(
        f"\n{args.fixture}, seeds {args.seeds}: open {counts['open'][0]}/{counts['open'][1]}, "
        f"close {counts['close'][0]}/{counts['close'][1]} (close tried only after a successful open), {took:.0f} s"
    )


if __name__ == "__main__":
    main()
