"""Fast-fidelity skills, step time and render time of the robosuite kitchen.

    python benchmarks/bench_sim.py [--scenes 100] [--steps 200]

For each of N seeded scenes it runs one attempt of every skill in a setting where the skill is
possible (it must succeed) or, where the scene makes it impossible (no power, a full
receptacle, a blocked turn, an object thrown in the trash can, whose floor the arm does not
reach), checks that the status names the cause. It then times a
robosuite ``env.step`` without rendering against raw ``mujoco.mj_step`` for the same number of
substeps, rendering per camera at 128 and 256 px, and the wall time per skill. Prints Markdown.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from sim import state as st  # noqa: E402
from sim.objects import instance_symbol  # noqa: E402
from sim.world import World  # noqa: E402


class Tally:
    def __init__(self) -> None:
        self.possible = defaultdict(int)
        self.succeeded = defaultdict(int)
        self.impossible = defaultdict(int)
        self.right_status = defaultdict(int)
        self.seconds = defaultdict(list)
        self.failures: list[str] = []

    def run(self, world: World, action: str, target: str, expected: str = "ActionSuccessful") -> bool:
        r = world.execute([(action, target)])[0]
        self.seconds[action].append(r.seconds)
        if expected == "ActionSuccessful":
            self.possible[action] += 1
            self.succeeded[action] += r.success
        else:
            self.impossible[action] += 1
            self.right_status[action] += r.status == expected
        if r.status != expected:
            self.failures.append(
                f"seed {world.spec.seed}: {action} {target}: {r.status} ({r.message}), expected {expected}"
            )
        return r.success


def episode(world: World, t: Tally, rng: np.random.Generator) -> None:
    """One attempt of every skill, each in a state where its outcome is known in advance."""
    fixtures = sorted(world.env.fixtures)
    t.run(world, "goto", str(rng.choice(fixtures)))
    t.run(world, "goto", "previous")
    # open / close
    box = str(rng.choice(world.onto.group("openable")))
    t.run(world, "goto", box)
    t.run(world, "open", box)
    t.run(world, "close", box)
    # toggle: the lamp needs power
    t.run(world, "goto", "lamp")
    t.run(world, "toggle", "lamp", "ActionSuccessful" if st.is_powered(world) else "ObjectUnpowered")
    # pickup and place: an accessible object, opening its container if needed
    free = sorted(o for o in world.active if world.is_accessible(o))
    obj = str(rng.choice(free))
    loc = st.location_of(world, obj)
    t.run(world, "goto", obj)
    if loc is not None and loc[1] in world.env.fixtures and st.is_open(world, loc[1]) is False:
        t.run(world, "open", loc[1])
    if t.run(world, "pickup", obj):
        dest = str(rng.choice(["table", "counter", "shelf", "trash_can"]))
        t.run(world, "goto", dest)
        spot = world.free_spot(dest, obj)
        t.run(world, "place", dest, "ActionSuccessful" if spot is not None else "ReceptacleIsFull")
    # fill, clean, pour: with a liquid container if the scene has a free one
    vessels = [o for o in world.active if instance_symbol(o) in ("mug", "bowl", "bottle") and world.is_accessible(o)]
    if vessels and world.held is None:
        v = vessels[0]
        loc = st.location_of(world, v)
        t.run(world, "goto", v)
        if loc is not None and loc[1] in world.env.fixtures and st.is_open(world, loc[1]) is False:
            t.run(world, "open", loc[1])
        in_bin = loc is not None and loc[1] == "trash_can"  # the bin's floor is below the arm's reach
        if t.run(world, "pickup", v, "TargetOutOfRange" if in_bin else "ActionSuccessful"):
            t.run(world, "goto", "sink")
            t.run(world, "fill", "sink")
            t.run(world, "clean", "sink")
            t.run(world, "pour", "sink")
    # base motions from the room centre
    world.set_base_pose(0.0, 0.0, float(rng.uniform(-np.pi, np.pi)))
    t.run(world, "rotate", str(rng.choice(["left_45", "left_90", "right_45", "right_90", "around"])))
    t.run(world, "move", str(rng.choice(["forward", "backward"])))
    t.run(world, "look_around", "none")
    t.run(world, "unsure", "none")


def bench_steps(world: World, steps: int) -> tuple[float, float, int]:
    env = world.env
    env.reset()
    action = np.zeros(env.action_dim)
    substeps = int(round(1.0 / (env.control_freq * env.model_timestep)))
    t0 = time.perf_counter()
    for _ in range(steps):
        env.step(action)
    env_step = (time.perf_counter() - t0) / steps
    m, d = env.sim.model._model, env.sim.data._data
    t0 = time.perf_counter()
    for _ in range(steps):
        for _ in range(substeps):
            mujoco.mj_step(m, d)
    raw = (time.perf_counter() - t0) / steps
    return env_step, raw, substeps


def bench_render(world: World, size: int, repeats: int) -> dict[str, float]:
    out = {}
    for cam in (world.cfg["robot"]["camera"], "overview"):
        r = world.renderer(size)
        r.render(world.d, cam)  # warm up
        t0 = time.perf_counter()
        for _ in range(repeats):
            r.render(world.d, cam)
        out[f"{cam} rgb+depth+seg"] = (time.perf_counter() - t0) / repeats
        t0 = time.perf_counter()
        for _ in range(repeats):
            r.render(world.d, cam, depth=False, seg=False)
        out[f"{cam} rgb"] = (time.perf_counter() - t0) / repeats
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=100)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--render-repeats", type=int, default=10)
    args = ap.parse_args()

    t0 = time.perf_counter()
    world = World(seed=0, camera_size=64)
    build = time.perf_counter() - t0
    tally = Tally()
    t0 = time.perf_counter()
    resets = []
    for seed in range(args.scenes):
        r0 = time.perf_counter()
        world.reset(seed)
        resets.append(time.perf_counter() - r0)
        episode(world, tally, np.random.default_rng(seed))
    skills_wall = time.perf_counter() - t0

    print(f"# sim benchmark ({platform.processor() or platform.machine()}, {os.cpu_count()} cores, fast fidelity)\n")
    print(
        f"env build + first scene: {build:.2f} s; scene reset (reused env): {1000 * statistics.mean(resets):.1f} ms mean"
    )
    print(f"{args.scenes} scenes of skills: {skills_wall:.1f} s\n")
    print("| skill | possible | succeeded | success rate | impossible | right status | wall time / call (ms) |")
    print("|---|---|---|---|---|---|---|")
    for action in world.onto.actions:
        p, s = tally.possible[action], tally.succeeded[action]
        i, rs = tally.impossible[action], tally.right_status[action]
        rate = f"{100 * s / p:.1f}%" if p else "-"
        ms = 1000 * statistics.mean(tally.seconds[action]) if tally.seconds[action] else float("nan")
        print(f"| {action} | {p} | {s} | {rate} | {i} | {rs}/{i} | {ms:.1f} |")
    if tally.failures:
        print("\nunexpected outcomes:")
        for f in tally.failures[:20]:
            print(f"- {f}")

    env_step, raw, substeps = bench_steps(world, args.steps)
    print("\n| step (no rendering) | ms |\n|---|---|")
    print(f"| robosuite env.step ({substeps} substeps, controllers) | {1000 * env_step:.2f} |")
    print(f"| raw mujoco.mj_step x {substeps} | {1000 * raw:.2f} |")
    print(f"| ratio | {env_step / raw:.2f} |")
    world.reset(0)
    print("\n| render (one camera) | 128 px (ms) | 256 px (ms) |\n|---|---|---|")
    r128 = bench_render(world, 128, args.render_repeats)
    r256 = bench_render(world, 256, args.render_repeats)
    for k in r128:
        print(f"| {k} | {1000 * r128[k]:.1f} | {1000 * r256[k]:.1f} |")


if __name__ == "__main__":
    main()
