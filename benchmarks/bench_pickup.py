"""Physics-fidelity pickups only: goto and pickup of accessible objects on open surfaces, per class.

    python benchmarks/bench_pickup.py [--first-seed 0] [--scenes 6] [--per-scene 3] [--only bowl cup mug tape]

For every seeded scene, up to ``--per-scene`` accessible objects resting on a fixture that is not
a closed container (sorted by name) are each tried from a fresh reset: ``goto`` the object, then
``pickup``. Prints one line per attempt (seed, object, support, status, message, how far the held
object is turned from how it stood, wall time) and a Markdown table of successes per object class. A failed goto is reported and not counted.
``--only`` keeps the objects of the given classes (``cup`` also takes ``cup_2``). ``--onto shelf``
moves each object, alone, onto that fixture (into it, opened, for a container) before its try:
the grasps under a board (compare ``--set physics.grasp.side_under=[]``).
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

import numpy as np  # noqa: E402
from bench_physics import add_overrides, on_open_surfaces, scene_config  # noqa: E402

from sim import state as st  # noqa: E402
from sim.objects import instance_symbol  # noqa: E402
from sim.world import World  # noqa: E402


def _up(world: World, obj: str) -> np.ndarray:
    """The object's own up axis in the world (how far a grasp turned it: 90 degrees is lying down)."""
    return world.d.xmat[world.env.movable_body_ids[obj]].reshape(3, 3)[:, 2].copy()


def turned(world: World, obj: str, up0: np.ndarray) -> float:
    """Degrees between the object's up axis now and ``up0`` (its ``_up`` before)."""
    return float(np.degrees(np.arccos(np.clip(up0 @ _up(world, obj), -1, 1))))


def report(tally: dict[str, list[int]], heading: str, done: str, seconds: float) -> None:
    """The success count over all tries, then a Markdown table per object class: tries and ``done``."""
    n, k = sum(v[0] for v in tally.values()), sum(v[1] for v in tally.values())
    print(f"\n{heading}: {k}/{n}, {seconds:.0f} s\n")
    print(f"| object | attempts | {done} |\n|---|---|---|")
    for sym, (a, b) in sorted(tally.items()):
        print(f"| {sym} | {a} | {b} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--scenes", type=int, default=6)
    ap.add_argument("--per-scene", type=int, default=3)
    ap.add_argument("--only", nargs="+", metavar="CLASS", help="only objects of these classes (e.g. the rings)")
    ap.add_argument(
        "--onto", metavar="FIXTURE", help="move each object onto (into) this fixture first (shelf, microwave)"
    )
    add_overrides(ap, "physics.grasp.side_under=[]")
    args = ap.parse_args()
    cfg = scene_config(ap, args)
    world = World(args.first_seed, fidelity="physics", config=cfg)
    tally: dict[str, list[int]] = defaultdict(lambda: [0, 0])
    t_all = time.perf_counter()
    for seed in range(args.first_seed, args.first_seed + args.scenes):
        world.reset(seed)
        objs = [o for o in on_open_surfaces(world) if not args.only or instance_symbol(o) in args.only]
        objs = objs[: args.per_scene]
        scenes = {o: seed for o in objs}
        if args.onto:  # each object moved onto (into) that fixture, alone there, from its own reset
            scenes = {}
            for obj in objs:
                spec = copy.deepcopy(world.spec)
                for o in spec.objects:
                    if o.id == obj:
                        o.on, o.xy, o.under = args.onto, None, None
                    elif o.on == args.onto or o.under == obj:  # nothing else there, nothing under it
                        o.on, o.xy, o.under = "floor_nowhere", None, None
                spec.objects = [o for o in spec.objects if o.on != "floor_nowhere"]
                kept = {o.id for o in spec.objects}
                spec.objects = [
                    o for o in spec.objects if o.under is None or o.under in kept
                ]  # none under a removed one
                if args.onto in spec.fixtures and world.onto.is_afforded("open", args.onto):
                    spec.fixtures[args.onto].open = True
                scenes[obj] = spec
        for obj in objs:
            try:
                world.reset(scenes[obj])
            except ValueError as e:  # no free spot there for it
                print(f"seed {seed} {obj}: not placed on {args.onto} ({e})", flush=True)
                continue
            support = st.location_of(world, obj)
            t0 = time.perf_counter()
            g = world.execute([("goto", obj)])[0]
            if not g.success:
                print(f"seed {seed} {obj}: goto {g.status} ({g.message})", flush=True)
                continue
            up0 = _up(world, obj)
            r = world.execute([("pickup", obj)])[0]
            tally[instance_symbol(obj)][0] += 1
            tally[instance_symbol(obj)][1] += r.success
            tilt = f", carried {turned(world, obj, up0):.0f} deg off" if r.success else ""
            print(
                f"seed {seed} {obj} on {support[1]}: {r.status} ({r.message}{tilt}) {time.perf_counter() - t0:.1f} s",
                flush=True,
            )
    seeds = f"{args.first_seed}..{args.first_seed + args.scenes - 1}"
    report(tally, f"Pickups in physics fidelity, seeds {seeds}", "held", time.perf_counter() - t_all)


if __name__ == "__main__":
    main()
