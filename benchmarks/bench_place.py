"""Physics-fidelity deliveries onto one fixture: pickup from an open surface, then place there.

    python benchmarks/bench_place.py --onto shelf [--first-seed 0] [--scenes 4] [--per-scene 2] [--objects mug,cup]

For every seeded scene, up to ``--per-scene`` accessible objects on open surfaces other than
``--onto`` (sorted by name; only those of ``--objects``' classes if given) are each tried from a fresh reset: ``goto`` and ``pickup`` the object
(a failure there is reported and not counted), then ``goto`` and ``place`` onto ``--onto`` (into it,
for a container: the scene then has its door or drawer open from the start). Prints one
line per try (seed, object, how it was grasped, the place's status and message, how far the object
is turned from how it stood, wall time) and the count per object class as Markdown. ``--back``: a
placed object is then picked up again from where it came to rest (a heat or repair mission takes
the thing back out of the microwave or the time machine), and the count is of round trips.
"""

from __future__ import annotations

import argparse
import copy
import os
import sys
import time
from collections import defaultdict
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_physics import add_overrides, on_open_surfaces, scene_config  # noqa: E402
from bench_pickup import _up, report, turned  # noqa: E402

from sim import state as st  # noqa: E402
from sim.objects import instance_symbol  # noqa: E402
from sim.world import World  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--onto", required=True, metavar="FIXTURE", help="where every object is put (shelf, table)")
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--scenes", type=int, default=4)
    ap.add_argument("--per-scene", type=int, default=2)
    ap.add_argument("--objects", default="", metavar="CLASSES", help="comma-separated object classes to try (all)")
    ap.add_argument("--back", action="store_true", help="then pick each placed object up again (the round trip)")
    add_overrides(ap, "physics.grasp.side_pitch=0")
    args = ap.parse_args()
    cfg = scene_config(ap, args)
    world = World(args.first_seed, fidelity="physics", config=cfg)
    if args.onto not in world.env.fixtures:
        ap.error(f"--onto {args.onto}: no such fixture; one of {', '.join(sorted(world.env.fixtures))}")
    only = {c.strip() for c in args.objects.split(",") if c.strip()}
    unknown = only - {instance_symbol(o) for o in world.env.movable_body_ids}
    if unknown:
        ap.error(f"--objects: no such object class {', '.join(sorted(unknown))}")
    motion = world.skills["pickup"].motion
    tally: dict[str, list[int]] = defaultdict(lambda: [0, 0])
    t_all = time.perf_counter()
    for seed in range(args.first_seed, args.first_seed + args.scenes):
        world.reset(seed)
        scene = seed
        if world.onto.is_afforded("open", args.onto):  # a container: its door or drawer open from the start,
            scene = copy.deepcopy(world.spec)  # and empty (a microwave holds one thing: full, nothing is tried)
            scene.fixtures[args.onto].open = True
            gone = {o.id for o in scene.objects if o.on == args.onto}
            scene.objects = [o for o in scene.objects if o.id not in gone and o.under not in gone]
            world.reset(scene)
        objs = [o for o in on_open_surfaces(world) if st.location_of(world, o)[1] != args.onto]
        objs = [o for o in objs if not only or instance_symbol(o) in only][: args.per_scene]
        for obj in objs:
            world.reset(scene)
            t0 = time.perf_counter()
            up0 = _up(world, obj)
            got = world.execute([("goto", obj), ("pickup", obj)])
            if not all(r.success for r in got):
                bad = next(r for r in got if not r.success)
                print(f"seed {seed} {obj}: {bad.action} {bad.status} ({bad.message}); not counted", flush=True)
                continue
            kind = motion.grasp_kind
            out = world.execute([("goto", args.onto), ("place", args.onto)])
            if args.back and all(r.success for r in out):
                out += world.execute([("pickup", obj)])
            ok = all(r.success for r in out)
            tally[instance_symbol(obj)][0] += 1
            tally[instance_symbol(obj)][1] += ok
            last = out[-1] if ok else next(r for r in out if not r.success)
            tilt = turned(world, obj, up0)
            print(
                f"seed {seed} {obj} ({kind} grasp): {last.action} {last.status} ({last.message}), "
                f"{tilt:.0f} deg from how it stood, {time.perf_counter() - t0:.1f} s",
                flush=True,
            )
    seeds = f"{args.first_seed}..{args.first_seed + args.scenes - 1}"
    what = "placed and taken back" if args.back else "placed"
    report(
        tally,
        f"{what.capitalize()} on the {args.onto} in physics fidelity, seeds {seeds}",
        what,
        time.perf_counter() - t_all,
    )


if __name__ == "__main__":
    main()
