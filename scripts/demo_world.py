"""Render a scripted sequence in the kitchen: open the fridge, pick the milk, place it on the table.

    python scripts/demo_world.py --out artifacts/demo_world [--size 256] [--seed 0]

Writes one PNG per action (robot camera beside the overview camera) and ``demo.mp4`` (or
``demo.gif`` when no ffmpeg plugin is available) under ``--out``.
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
import numpy as np  # noqa: E402

from sim.scene import SceneSpec  # noqa: E402
from sim.world import World  # noqa: E402

PLAN = [("goto", "fridge"), ("open", "fridge"), ("pickup", "milk"), ("goto", "table"), ("place", "table")]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, required=True)
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--hold", type=int, default=6, help="video frames per action")
    args = ap.parse_args()

    spec = SceneSpec.from_dict(
        {
            "seed": args.seed,
            "objects": [
                {"id": "milk", "on": "fridge"},
                {"id": "apple", "on": "table"},
                {"id": "bowl", "on": "counter"},
            ],
        }
    )
    world = World(spec, camera_size=args.size)
    args.out.mkdir(parents=True, exist_ok=True)
    frames = []

    def snapshot(label: str) -> None:
        head = world.render(size=args.size).rgb
        over = world.render(camera="overview", size=args.size).rgb
        frame = np.concatenate([head, over], axis=1)
        imageio.imwrite(args.out / f"{len(frames) // args.hold:02d}_{label}.png", frame)
        frames.extend([frame] * args.hold)

    snapshot("start")
    for action, target in PLAN:
        result = world.execute([(action, target)])[0]
        print(f"{action} {target}: {result.status} {result.message}")
        snapshot(f"{action}_{target}")
        if not result.success:
            break
    print("final:", [p for p in world.predicates() if "milk" in p or p[0] in ("open", "holding")])
    try:
        imageio.mimwrite(args.out / "demo.mp4", frames, fps=6, macro_block_size=1)
        print(f"wrote {args.out / 'demo.mp4'}")
    except Exception as e:  # no ffmpeg plugin: fall back to a GIF
        imageio.mimwrite(args.out / "demo.gif", frames, duration=1 / 6)
        print(f"wrote {args.out / 'demo.gif'} ({e.__class__.__name__}: no mp4)")


if __name__ == "__main__":
    main()
