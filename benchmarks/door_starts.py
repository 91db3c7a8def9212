"""How far a door carried open goes before the base meets a neighbour: from the approach pose, and from
the start ``PhysicsMotion`` opens it from (``articulation.open_shifts``), over a Table 4 suite's scenes.

    python benchmarks/door_starts.py [--out benchmarks/results/physics_oracle_efda1c5] [--per-type 30 --seed 5000]

Kinematic (the base's poses along the carry checked against the floor plan, as ``PhysicsMotion.open_reach``
does before an open), so a suite of 360 scenes takes a minute. Every carried door of every distinct scene
is counted once (the fuse box's and the microwave's, opened by the arm alone, are not carried). The
suite is ``OUT/suites/`` of a ``table4_runs.py`` directory, generated as it does where there is none.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections import defaultdict
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/physics_oracle_efda1c5")
    ap.add_argument("--per-type", type=int, default=30)
    ap.add_argument("--seed", type=int, default=5000)
    args = ap.parse_args(argv)
    import numpy as np
    import table4_runs
    from tqdm import tqdm

    from runtime.agent.missions import read_suite
    from sim.physics_motion import PhysicsMotion
    from sim.scene import SceneSpec
    from sim.world import World

    sdir = table4_runs.suites(args.out, args.per_type, args.seed)
    scenes = {}
    for f in sorted(sdir.glob("*.jsonl")):
        for row in read_suite(f):
            scenes.setdefault(str(row["scene"]), SceneSpec.from_dict(row["scene"]))
    world, motion = None, PhysicsMotion()
    before, after, shifted = defaultdict(list), defaultdict(list), defaultdict(int)
    for spec in tqdm(list(scenes.values()), desc="scenes", unit="scene"):
        world = world or World(spec, fidelity="fast")
        world.reset(spec)
        small = world.cfg["physics"]["articulation"].get("arm_only", [])
        for name, fx in world.env.fixtures.items():
            if "door_hinge" not in fx.joint_specs_local or name in small:
                continue
            joint, site = fx.name_of("door_hinge"), fx.name_of("handle")
            reach = motion.open_reach(world, joint, name, site, fx.joint_specs_local["door_hinge"].open)
            chosen = motion._open_stance(world, joint, name, site, fx.joint_specs_local["door_hinge"].open)
            first = reach[0][1] or 0.0
            before[name].append(first)
            after[name].append(first if chosen is None else next(w for p, w in reach if p == chosen))
            shifted[name] += chosen is not None
    print(f"{len(scenes)} scenes of {sdir}")
    print(
        "| door | doors | under 1.0 rad (approach pose) | under 1.0 rad (start chosen) | under 1.2 rad (approach / chosen) | median rad (approach / chosen) | started aside |"
    )
    print("|---|---|---|---|---|---|---|")
    for name in sorted(before):
        b, a = np.array(before[name]), np.array(after[name])
        print(
            f"| {name} | {len(b)} | {int((b < 1.0).sum())} | {int((a < 1.0).sum())} | {int((b < 1.2).sum())} / {int((a < 1.2).sum())}"
            f" | {np.median(b):.2f} / {np.median(a):.2f} | {shifted[name]} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
