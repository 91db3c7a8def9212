"""Open and close one fixture in physics fidelity over seeded scenes, one fresh ``World`` per seed.

    python benchmarks/bench_doors.py --fixture cabinet --seeds 0 1 2 3 4
    python benchmarks/bench_doors.py --fixture fridge --suite OUT/suites/chill_deliver.jsonl --missions chill_deliver-000

``--suite``: the scenes of a mission suite (``beast missions --make-suite``; all its missions, or
those named by ``--missions``) instead of seeded ones. A failed action also prints what the robot
touches then (arm link or base against which body): a blocked arm shows there.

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
    ap.add_argument("--suite", help="a mission suite (JSONL): its missions' scenes instead of --seeds")
    ap.add_argument("--missions", nargs="+", help="with --suite: only these mission ids")
    args = ap.parse_args()
    from sim.ontology import default_ontology
    from sim.world import World

    openable = default_ontology().group("openable")
    if args.fixture not in openable:
        ap.error(f"--fixture {args.fixture!r} is not openable; use one of {', '.join(openable)}")
    scenes = mission_scenes(ap, args.suite, args.missions) if args.suite else [(f"seed {s}", s) for s in args.seeds]
    counts: dict[str, list[int]] = {"open": [0, 0], "close": [0, 0]}
    t0 = time.perf_counter()
    for name, scene in scenes:
        w = World(scene if isinstance(scene, int) else 0, fidelity="physics")
        if not isinstance(scene, int):
            w.reset(scene)
        for action in ("goto", "open", "close"):
            r = w.execute([(action, args.fixture)])[0]
            print(f"{name} {action} {args.fixture}: {r.status} ({r.message})", flush=True)
            if action in counts:
                counts[action][0] += r.success
                counts[action][1] += 1
            if not r.success:
                print(f"  touching: {', '.join(robot_contacts(w)) or 'nothing'}")
                break
    took = time.perf_counter() - t0
    what = f"{len(scenes)} scenes of {args.suite}" if args.suite else f"seeds {args.seeds}"
    print(
        f"\n{args.fixture}, {what}: open {counts['open'][0]}/{counts['open'][1]}, "
        f"close {counts['close'][0]}/{counts['close'][1]} (close tried only after a successful open), {took:.0f} s"
    )


def mission_scenes(ap: argparse.ArgumentParser, suite: str, ids: list[str] | None) -> list[tuple[str, object]]:
    """(mission id, scene spec) for the missions of ``suite`` (only ``ids`` when given)."""
    from runtime.agent.missions import SuiteError, read_suite
    from sim.scene import SceneSpec

    try:
        rows = read_suite(suite)
    except SuiteError as e:
        ap.error(str(e))
    unknown = sorted(set(ids or []) - {r["id"] for r in rows})
    if unknown:
        ap.error(f"--missions {unknown[0]!r} is not in {suite}")
    rows = [r for r in rows if not ids or r["id"] in ids]
    return [(r["id"], SceneSpec.from_dict(r["scene"]) if "scene" in r else int(r["scene_seed"])) for r in rows]


def robot_contacts(world) -> list[str]:
    """'robot body against other body' for every contact between the robot and the rest now."""
    import mujoco

    m, d = world.m, world.d
    robot = set(world.skills["goto"].motion._ctx(world)["robot_bodies"])
    name = lambda b: mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, int(b))  # noqa: E731
    pairs = set()
    for i in range(d.ncon):
        b1, b2 = m.geom_bodyid[d.contact[i].geom1], m.geom_bodyid[d.contact[i].geom2]
        if (b1 in robot) != (b2 in robot):
            r, o = (b1, b2) if b1 in robot else (b2, b1)
            pairs.add(f"{name(r)} against {name(o)}")
    return sorted(pairs)


if __name__ == "__main__":
    main()
