"""Render a heat-and-deliver mission in physics fidelity to an MP4: bread from the counter, heated in
the microwave, delivered to the table, every motion through the robot's own controllers.

    python scripts/demo_physics.py --out artifacts/demo_physics [--size 128] [--every 4] [--seed 7]

A frame is rendered every ``--every`` control steps (a free camera following the robot, 128 px by
default, beside the robot's head camera). The mission runs action by action and stops at the first
that does not succeed (as ``World.execute`` would); the log lists each action's status and the
final predicates, so the video shows as much of the mission as works. Writes ``demo.mp4`` (GIF
without an ffmpeg plugin) and ``log.txt`` under ``--out``; exits 1 (after writing both) when an
action failed, naming it.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import imageio.v2 as imageio  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from sim.camera import new_renderer  # noqa: E402
from sim.scene import SceneSpec  # noqa: E402
from sim.world import World  # noqa: E402

PLAN = [
    ("goto", "microwave"),
    ("open", "microwave"),  # first: a hand that holds the bread cannot take the handle
    ("goto", "counter"),
    ("pickup", "bread"),
    ("goto", "microwave"),
    ("place", "microwave"),
    ("close", "microwave"),
    ("toggle", "microwave"),
    ("open", "microwave"),
    ("pickup", "bread"),
    ("goto", "table"),
    ("place", "table"),
]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--every", type=int, default=4, help="control steps between rendered frames")
    ap.add_argument("--seed", type=int, default=7, help="scene seed (7: the measured run in docs/BENCHMARKS.md)")
    args = ap.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    spec = SceneSpec.from_dict(
        {
            "seed": args.seed,
            "powered": True,
            "fixtures": {"table": {"slot": 1, "colour": "white"}, "fridge": {"slot": 4}},
            "objects": [
                {"id": "bread", "on": "counter"},
                {"id": "mug", "on": "counter"},
                {"id": "bowl", "on": "table"},
            ],
        }
    )
    world = World(spec, fidelity="physics")
    motion = world.skills["goto"].motion
    renderer = new_renderer(world.m, args.size, args.size)
    cam = mujoco.MjvCamera()
    cam.distance, cam.elevation = 2.6, -35.0
    frames: list[np.ndarray] = []

    def frame(w: World) -> None:
        x, y, yaw = w.base_pose()
        cam.lookat[:] = (x + 0.4 * np.cos(yaw), y + 0.4 * np.sin(yaw), 0.7)
        cam.azimuth = float(np.degrees(yaw)) + 25.0  # from behind the robot, out in the room
        renderer.update_scene(w.d, cam)
        follow = renderer.render().copy()
        head = w.render(size=args.size).rgb
        frames.append(np.concatenate([follow, head], axis=1))

    def observer(w: World) -> None:
        if motion.steps % args.every == 0:
            frame(w)

    motion.observer = observer
    frame(world)
    lines = []
    failed = None
    for action, target in PLAN:
        s0 = motion.steps
        r = world.execute([(action, target)])[0]
        lines.append(
            f"{action} {target}: {r.status} ({r.message}), {motion.steps - s0} control steps, {r.seconds:.1f} s"
        )
        print(lines[-1], flush=True)
        if not r.success:
            failed = f"{action} {target}: {r.status} ({r.message})"
            break
    motion.observer = None
    for _ in range(8):
        frame(world)
    preds = world.predicates()
    lines.append(
        "final: " + ", ".join(" ".join(p) for p in preds if p[0] in ("heated", "on", "inside", "open", "closed"))
    )
    (args.out / "log.txt").write_text("\n".join(lines) + "\n")
    try:
        path = args.out / "demo.mp4"
        imageio.mimsave(path, frames, fps=10, macro_block_size=1)
    except (ValueError, ImportError):  # no ffmpeg plugin
        path = args.out / "demo.gif"
        imageio.mimsave(path, frames, duration=0.1)
    renderer.close()
    print(f"{len(frames)} frames -> {path}")
    if failed:
        sys.exit(f"the mission stopped at {failed}; {path} shows it up to there")


if __name__ == "__main__":
    main()
