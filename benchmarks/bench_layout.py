"""Fixtures in each other's way: how many scenes have two fixtures touching, closed and with every
door and drawer open, over seeded scenes or a mission suite's stored scenes.

    python benchmarks/bench_layout.py --seeds 300
    python benchmarks/bench_layout.py --suite benchmarks/results/physics_oracle_a7b122d/suites --per-suite 10

``--suite``: a suite file or a folder of them (``beast missions --make-suite``); their scene specs
are loaded as they were written, so a suite made before the sampler's layout check shows the old
layouts. Prints the counts, the clashing pairs with their slots, and the sampler's time per scene.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections import Counter
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=100, help="seeded scenes 0..N-1 (default 100)")
    ap.add_argument("--suite", type=Path, help="a suite JSONL or a folder of them instead of seeds")
    ap.add_argument("--per-suite", type=int, default=10, help="with --suite: the first N missions of each file")
    args = ap.parse_args()
    from runtime.agent.missions import SuiteError, read_suite
    from sim import state as st
    from sim.scene import SceneSpec, sample_scene
    from sim.world import World

    if args.suite is not None:
        files = sorted(args.suite.glob("*.jsonl")) if args.suite.is_dir() else [args.suite]
        if not files:
            ap.error(f"--suite {args.suite}: no .jsonl suite files there")
        scenes = []
        for f in files:
            try:
                rows = read_suite(f)[: args.per_suite]
            except SuiteError as e:
                ap.error(str(e))
            scenes += [SceneSpec.from_dict(r["scene"]) for r in rows if "scene" in r]
    else:
        t0 = time.perf_counter()
        for s in range(args.seeds):
            sample_scene(s)
        took = 1000 * (time.perf_counter() - t0) / max(1, args.seeds)
        print(f"sampler: {took:.1f} ms per scene (the layout check included)")
        scenes = list(range(args.seeds))  # the world's own draw (it redraws an unplaceable one)
    w = World(0, fidelity="fast")
    pairs: Counter = Counter()
    closed = opened = 0
    for spec in scenes:
        w.reset(spec)
        slots = {k: f.slot for k, f in w.spec.fixtures.items()}
        now = st.fixture_contacts(w)
        st.open_every_part(w)
        wide = st.fixture_contacts(w)
        closed += bool(now)
        opened += bool(wide)
        for a, b in wide:
            pairs[f"{a} (slot {slots.get(a)}) / {b} (slot {slots.get(b)})"] += 1
    n = len(scenes)
    print(f"{n} scenes: fixtures touching {closed}/{n} closed, {opened}/{n} with every door and drawer open")
    for k, v in pairs.most_common(20):
        print(f"  {v} x {k}")


if __name__ == "__main__":
    main()
