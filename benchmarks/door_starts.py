"""How far a door carried open goes before the base meets a neighbour: from the approach pose, and from
the start ``PhysicsMotion`` opens it from (``articulation.open_shifts``), over a Table 4 suite's scenes.

    python benchmarks/door_starts.py [--out benchmarks/results/physics_oracle_efda1c5] [--per-type 30 --seed 5000]
    python benchmarks/door_starts.py --open-far 0.75 [--ids-from benchmarks/results/physics_oracle_rerun_main_c743183]

``--open-far F`` counts, beside the configured ``articulation.open_far``, the doors whose chosen start would
change with F in its place (and how far they would then go); with ``--ids-from DIR`` (a ``table4_runs``
directory or combined view) it also prints the missions of DIR that open such a door in such a scene:
the ones to re-run for the change.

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
    ap.add_argument("--open-far", type=float, default=None, help="compare the chosen starts with this open_far")
    ap.add_argument("--ids-from", type=Path, default=None, help="with --open-far: the missions of this run to re-run")
    args = ap.parse_args(argv)
    if args.ids_from is not None and args.open_far is None:
        ap.error("--ids-from needs --open-far (the missions it names are those the changed threshold affects)")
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
    changed, changed_scenes = defaultdict(list), set()
    for key, spec in tqdm(list(scenes.items()), desc="scenes", unit="scene"):
        world = world or World(spec, fidelity="fast")
        world.reset(spec)
        small = world.cfg["physics"]["articulation"].get("arm_only", [])
        for name, fx in world.env.fixtures.items():
            if "door_hinge" not in fx.joint_specs_local or name in small:
                continue
            joint, site = fx.name_of("door_hinge"), fx.name_of("handle")
            hinge = fx.joint_specs_local["door_hinge"]
            reach = motion.open_reach(world, joint, name, site, hinge.open)
            travel = abs(hinge.open - hinge.closed)
            chosen = motion.pick_start(reach, float(world.cfg["physics"]["articulation"]["open_far"]) * travel)
            first = reach[0][1] or 0.0
            before[name].append(first)
            went = first if chosen is None else next(w for p, w in reach if p == chosen)
            after[name].append(went)
            shifted[name] += chosen is not None
            if args.open_far is not None:
                other = motion.pick_start(reach, args.open_far * travel)
                if other != chosen:
                    alt = first if other is None else next(w for p, w in reach if p == other)
                    changed[name].append((went, alt))
                    changed_scenes.add((key, name))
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
    if args.open_far is not None:
        print(f"\nopen_far {args.open_far} in place of {world.cfg['physics']['articulation']['open_far']}:")
        print("| door | start changed | median rad now / then | doors that then go less far |")
        print("|---|---|---|---|")
        for name in sorted(before):
            c = np.array(changed[name]).reshape(-1, 2)
            med = f"{np.median(c[:, 0]):.2f} / {np.median(c[:, 1]):.2f}" if len(c) else "-"
            print(f"| {name} | {len(c)} | {med} | {int((c[:, 1] < c[:, 0]).sum())} |")
    if args.ids_from is not None:
        ids = []
        for f in sorted(sdir.glob("*.jsonl")):
            ran = {r["id"]: r for r in table4_runs.finished(args.ids_from, f.stem)[0]}
            for row in read_suite(f):
                opened = {
                    s["target"]
                    for u in ran.get(row["id"], {}).get("transcript", [])
                    for s in u["steps"]
                    if s["action"] == "open"
                }
                if any((str(row["scene"]), d) in changed_scenes for d in opened):
                    ids.append(row["id"])
        print(f"\n{len(ids)} missions of {args.ids_from} open a door whose start changes:")
        print(" ".join(ids))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
