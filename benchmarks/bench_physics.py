"""Physics-fidelity skills over seeded scenes: success, failure modes, wall time, control steps, ratio to fast.

    python benchmarks/bench_physics.py [--scenes 10] [--first-seed 0]

For each seeded scene it runs one episode in which every skill is attempted in a state where it
is possible (the Skill's own preconditions hold): goto a fixture, rotate, move, goto/pickup an
accessible object on a surface, place it on the table or counter, fill/clean/pour when it holds
liquid (mug, cup, bowl), toggle the colour changer's button (after the fuse box lever if the
scene is unpowered), open and close one openable. A step whose setup failed (no object held) is
skipped, not counted. The same action sequence is then replayed in ``fast`` fidelity: a step that fast also
refuses (its precondition fails, e.g. a turn that would hit a fixture) is not a physics failure,
so the table gives the physics success rate over the steps fast succeeded in, and how often both
fidelities returned the same status. Prints Markdown: per skill, attempts, successes, those rates,
mean wall time, mean control steps, fast wall time and the ratio, then the failure modes
(status: message) per skill.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import numpy as np  # noqa: E402

from sim import state as st  # noqa: E402
from sim.objects import instance_symbol  # noqa: E402
from sim.scene import load_scene_config, override_config  # noqa: E402
from sim.world import World  # noqa: E402

LIQUID = ("mug", "cup", "bowl")  # fill, clean and pour need one of these held


def on_open_surfaces(world: World) -> list[str]:
    """Accessible objects resting on a fixture that is not a container, sorted by name."""
    return [
        o
        for o in sorted(world.active)
        if world.is_accessible(o)
        and (loc := st.location_of(world, o)) is not None
        and loc[1] in world.env.fixtures
        and loc[1] not in st.CONTAINERS
    ]


def episode(world: World, rng: np.random.Generator, log: list) -> None:
    """One attempt of every skill on the physics world; ``log`` gets (action, target, result, steps)."""
    motion = world.skills["goto"].motion

    def run(action: str, target: str) -> bool:
        s0 = motion.steps
        r = world.execute([(action, target)])[0]
        log.append((action, target, r, motion.steps - s0))
        return r.success

    fixtures = sorted(f for f in world.env.fixtures if f not in ("lamp", "fuse_box"))
    run("goto", str(rng.choice(fixtures)))
    run("rotate", str(rng.choice(["left_90", "right_90", "left_45"])))
    run("move", "backward")
    # pickup: an accessible object resting on an open surface
    free = on_open_surfaces(world)
    obj = str(rng.choice(free)) if free else None
    if obj is not None and run("goto", obj) and run("pickup", obj):
        if instance_symbol(obj) in LIQUID and run("goto", "sink"):
            run("fill", "sink")
            run("clean", "sink")
            bowls = [b for b in world.active if instance_symbol(b) == "bowl" and b != obj]
            run("pour", "sink" if not bowls else bowls[0])
        dest = "table" if st.location_of(world, obj) != ("on", "table") else "counter"
        if world.held == obj and run("goto", dest):
            run("place", dest)
    # toggle: power first if needed (opens the fuse box and throws the lever), then a button
    if not st.is_powered(world) and run("goto", "fuse_box") and run("open", "fuse_box"):
        run("toggle", "lever")
    if st.is_powered(world) and run("goto", "color_changer"):
        run("toggle", str(rng.choice(["button_red", "button_green", "button_blue"])))
    box = str(rng.choice([b for b in ("cabinet", "fridge", "microwave", "drawer") if b in world.env.fixtures]))
    if run("goto", box) and run("open", box):
        run("close", box)


def replay_fast(world: World, seed: int, actions: list[tuple[str, str]]) -> list:
    world.reset(seed)
    return [world.execute([a])[0] for a in actions]


def add_overrides(ap: argparse.ArgumentParser, example: str = "physics.control_every=2") -> None:
    """``--set KEY=VALUE ...``: overrides of the scene config (conf/scene/default.yaml)."""
    ap.add_argument("--set", nargs="+", default=[], metavar="KEY=VALUE", help=f"scene config overrides ({example})")


def scene_config(ap: argparse.ArgumentParser, args: argparse.Namespace) -> dict:
    """The scene config with ``args.set`` applied; an unknown key is the parser's one-line error."""
    try:
        return override_config(load_scene_config(), args.set)
    except ValueError as e:
        ap.error(str(e))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=10)
    ap.add_argument("--first-seed", type=int, default=0)
    add_overrides(ap)
    args = ap.parse_args()
    cfg = scene_config(ap, args)
    t0 = time.perf_counter()
    phys = World(args.first_seed, fidelity="physics", config=cfg)
    fast = World(args.first_seed, fidelity="fast", config=cfg)
    tried, ok, secs, steps, fast_secs = Counter(), Counter(), defaultdict(list), defaultdict(list), defaultdict(list)
    possible, ok_possible, same = Counter(), Counter(), Counter()
    modes: dict[str, Counter] = defaultdict(Counter)
    for seed in range(args.first_seed, args.first_seed + args.scenes):
        phys.reset(seed)
        log: list = []
        episode(phys, np.random.default_rng(seed), log)
        for action, _target, r, n in log:
            tried[action] += 1
            ok[action] += r.success
            secs[action].append(r.seconds)
            steps[action].append(n)
            if not r.success:
                modes[action][f"{r.status}: {r.message.split('(')[0].strip()}"] += 1
        for (action, _t, r, _n), rf in zip(log, replay_fast(fast, seed, [(a, t) for a, t, _, _ in log]), strict=True):
            fast_secs[action].append(rf.seconds)
            same[action] += r.status == rf.status
            if rf.success:
                possible[action] += 1
                ok_possible[action] += r.success
        print(f"seed {seed}: {sum(x[2].success for x in log)}/{len(log)} ok", file=sys.stderr, flush=True)
    total = time.perf_counter() - t0
    print(
        f"Physics fidelity, {args.scenes} seeded scenes (seeds {args.first_seed}..{args.first_seed + args.scenes - 1}), "
        f"{platform.processor() or platform.machine()}, {total:.0f} s in all\n"
    )
    print(
        "| skill | attempts | success | fast succeeded | physics success where fast did | same status as fast "
        "| wall s (mean) | control steps (mean) | fast wall s | physics / fast |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for action in ("goto", "rotate", "move", "pickup", "place", "fill", "clean", "pour", "toggle", "open", "close"):
        if not tried[action]:
            continue
        ps, fs = float(np.mean(secs[action])), float(np.mean(fast_secs[action])) if fast_secs[action] else float("nan")
        rate = f"{ok_possible[action]}/{possible[action]} ({ok_possible[action] / max(possible[action], 1):.0%})"
        print(
            f"| {action} | {tried[action]} | {ok[action]} | {possible[action]} | {rate} | {same[action]}/{tried[action]} "
            f"| {ps:.2f} | {np.mean(steps[action]):.0f} | {fs:.3f} | {ps / fs:.0f}x |"
        )
    print("\nFailure modes:\n")
    for action, c in modes.items():
        for mode, n in c.most_common():
            print(f"- {action}: {n} x {mode}")


if __name__ == "__main__":
    main()
