"""Physics-fidelity pickups only: goto and pickup of accessible objects on open surfaces, per class.

    python benchmarks/bench_pickup.py [--first-seed 0] [--scenes 6] [--per-scene 3] [--only bowl cup mug tape]
    python benchmarks/bench_pickup.py --suite benchmarks/results/physics_oracle_3359bb3/suites --only spoon

For every seeded scene, up to ``--per-scene`` accessible objects resting on a fixture that is not
a closed container (sorted by name) are each tried from a fresh reset: ``goto`` the object, then
``pickup``. Prints one line per attempt (seed, object, support, status, message, how far the held
object is turned from how it stood, wall time) and a Markdown table of successes per object class. A failed goto is reported and not counted.
``--only`` keeps the objects of the given classes (``cup`` also takes ``cup_2``). ``--onto shelf``
moves each object, alone, onto that fixture (into it, opened, for a container) before its try:
the grasps under a board (compare ``--set physics.grasp.side_under=[]``). ``--robot-opens``: the
container starts closed and the robot opens it itself (``goto``, ``open``) before the object's
``goto``: its door then stands where the robot's pull left it, as in the missions (a failed open is
reported and not counted). ``--suite`` takes the
scenes of a mission suite instead (a ``beast missions --make-suite`` JSONL file, or a directory of
them: Table 4's), each mission's scene in turn from the ``--first-seed``-th on (``--scenes``: how
many; 0: all), so that the pickups are tried where the missions try them.
"""

from __future__ import annotations

import argparse
import ast
import copy
import json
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
from tqdm import tqdm  # noqa: E402

from sim import state as st  # noqa: E402
from sim.objects import instance_symbol  # noqa: E402
from sim.scene import SceneSpec  # noqa: E402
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


def suite_scenes(path: Path) -> list[tuple[str, SceneSpec]]:
    """(mission id, scene) of every mission in a suite file, or in the ``*.jsonl`` files of a directory."""
    files = sorted(path.glob("*.jsonl")) if path.is_dir() else [path]
    if not files or not all(f.is_file() for f in files):
        raise SystemExit(f"bench_pickup: no mission suite at {path} (a JSONL file or a directory of them)")
    out = []
    for f in files:
        for line in f.read_text().splitlines():
            if line.strip():
                try:
                    m = json.loads(line)
                    scene = ast.literal_eval(m["scene"]) if isinstance(m["scene"], str) else m["scene"]
                    out.append((str(m["id"]), SceneSpec.from_dict(scene)))
                except (ValueError, SyntaxError, KeyError, TypeError) as e:
                    raise SystemExit(
                        f"bench_pickup: {f}: not a mission suite line ({e}); make one with beast missions --make-suite"
                    ) from None
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--scenes", type=int, default=6)
    ap.add_argument("--per-scene", type=int, default=3)
    ap.add_argument("--only", nargs="+", metavar="CLASS", help="only objects of these classes (e.g. the rings)")
    ap.add_argument(
        "--onto", metavar="FIXTURE", help="move each object onto (into) this fixture first (shelf, microwave)"
    )
    ap.add_argument("--suite", type=Path, metavar="PATH", help="the scenes of this mission suite (file or directory)")
    ap.add_argument(
        "--robot-opens",
        action="store_true",
        help="with --onto a container: it starts closed and the robot opens it (goto, open) before the pickup",
    )
    add_overrides(ap, "physics.grasp.side_under=[]")
    args = ap.parse_args()
    if args.robot_opens and not args.onto:
        ap.error("--robot-opens needs --onto FIXTURE (the container the robot opens)")
    cfg = scene_config(ap, args)
    if args.suite is not None:
        chosen = suite_scenes(args.suite)[args.first_seed :]
        chosen = chosen[: args.scenes] if args.scenes else chosen
    else:
        chosen = [(f"seed {seed}", seed) for seed in range(args.first_seed, args.first_seed + args.scenes)]
    world = World(chosen[0][1] if chosen else args.first_seed, fidelity="physics", config=cfg)
    if args.robot_opens and not world.onto.is_afforded("open", args.onto):
        ap.error(f"--robot-opens: {args.onto} does not open; name a container (microwave, time_machine, fridge, ...)")
    tally: dict[str, list[int]] = defaultdict(lambda: [0, 0])
    t_all = time.perf_counter()
    for seed, scene in tqdm(chosen, desc="scenes", unit="scene", disable=None):
        world.reset(scene)
        objs = [o for o in on_open_surfaces(world) if not args.only or instance_symbol(o) in args.only]
        objs = objs[: args.per_scene]
        scenes = {o: scene for o in objs}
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
                    spec.fixtures[args.onto].open = not args.robot_opens
                scenes[obj] = spec
        for obj in objs:
            try:
                world.reset(scenes[obj])
            except ValueError as e:  # no free spot there for it
                print(f"{seed} {obj}: not placed on {args.onto} ({e})", flush=True)
                continue
            support = st.location_of(world, obj)
            if args.robot_opens and args.onto in world.env.fixtures:
                opened = world.execute([("goto", args.onto), ("open", args.onto)])
                if not opened[-1].success:
                    print(
                        f"{seed} {obj}: {opened[-1].action} {args.onto} {opened[-1].status} ({opened[-1].message})",
                        flush=True,
                    )
                    continue
            t0 = time.perf_counter()  # the goto and the pickup, as without --robot-opens
            g = world.execute([("goto", obj)])[0]
            if not g.success:
                print(f"{seed} {obj}: goto {g.status} ({g.message})", flush=True)
                continue
            up0 = _up(world, obj)
            r = world.execute([("pickup", obj)])[0]
            tally[instance_symbol(obj)][0] += 1
            tally[instance_symbol(obj)][1] += r.success
            tilt = f", carried {turned(world, obj, up0):.0f} deg off" if r.success else ""
            print(
                f"{seed} {obj} on {support[1]}: {r.status} ({r.message}{tilt}) {time.perf_counter() - t0:.1f} s",
                flush=True,
            )
    seeds = f"{chosen[0][0]}..{chosen[-1][0]}" if chosen else "none"
    where = f" of {args.suite}" if args.suite is not None else ""
    report(tally, f"Pickups in physics fidelity, {seeds}{where}", "held", time.perf_counter() - t_all)


if __name__ == "__main__":
    main()
