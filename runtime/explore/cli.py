"""``beast explore [--seed N | --scene spec.yaml] --out DIR``: explore one scene and write what it found.

Writes ``DIR/acsg.json`` and ``DIR/acsg.png`` (the action-conditioned scene graph),
``DIR/ground_truth.json`` (the ACSG an ideal explorer builds, for comparison), ``DIR/frames/``
(every view the explorer fused), and ``DIR/metrics.json`` (the scene's exploration metrics and
what it could not do). Progress goes to stderr; bad input is one line on stderr and exit 2.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import asdict
from pathlib import Path
from typing import Any, NoReturn

from sim.files import atomic_directory, atomic_write_json


class _OneLineParser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        sys.stderr.write(f"beast explore: error: {message}\n")
        raise SystemExit(2)


def _parser() -> argparse.ArgumentParser:
    p = _OneLineParser(prog="beast explore", description="RoboEXP exploration of a kitchen scene")
    src = p.add_mutually_exclusive_group()
    src.add_argument("--seed", type=int, help="sample the scene from this seed (default 0)")
    src.add_argument("--scene", type=Path, help="a SceneSpec YAML/JSON file")
    p.add_argument("--out", type=Path, required=True, help="output directory")
    p.add_argument(
        "--decision",
        choices=["commonsense", "naive", "llm"],
        default=None,
        help="decision module (default: conf/explore/default.yaml decision.backend)",
    )
    p.add_argument("--config", type=Path, default=None, help="an explore config instead of conf/explore/default.yaml")
    p.add_argument("--no-frames", action="store_true", help="do not write the views")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    return p


def _fail(message: str) -> int:
    sys.stderr.write(f"beast explore: error: {message}\n")
    return 2


def explore_main(argv: list[str] | None = None, world: Any = None) -> int:
    """The ``beast explore`` command; ``world`` reuses an existing :class:`sim.world.World` (tests).

    Reuse matters beyond speed: a second ``World`` over the same cached env snapshots the model as
    the first one left it (parked objects without collisions), so build one per process.
    """
    args = _parser().parse_args(argv)
    import logging

    logging.getLogger("robosuite_logs").disabled = True  # its import-time warnings are not ours to show
    if args.seed is not None and args.seed < 0:
        return _fail(f"--seed must be >= 0, got {args.seed}")
    if args.out.exists() and not args.out.is_dir():
        return _fail(f"--out {args.out} exists and is not a directory")
    if args.scene is not None and not args.scene.is_file():
        return _fail(f"--scene {args.scene}: no such file")
    if args.config is not None and not args.config.is_file():
        return _fail(f"--config {args.config}: no such file")

    from runtime.explore.explorer import Explorer, load_explore_config
    from runtime.explore.metrics import ground_truth_acsg, score, state_snapshot
    from runtime.explore.world_rules import RuledWorld
    from sim import state as st
    from sim.scene import SceneError, SceneSpec

    try:
        cfg = load_explore_config(args.config)
    except Exception as e:  # noqa: BLE001  (a malformed config is bad input)
        return _fail(f"--config {args.config}: {e.__class__.__name__}: {str(e).splitlines()[0] if str(e) else ''}")
    log = (lambda _m: None) if args.quiet else (lambda m: print(f"[explore] {m}", file=sys.stderr, flush=True))
    try:
        scene: Any = SceneSpec.load(args.scene) if args.scene is not None else int(args.seed or 0)
        from sim.world import World

        if world is None:
            log("building the world (the first build compiles the model)")
            world = World(scene)
        else:
            world.reset(scene)
        world = RuledWorld(world)
    except SceneError as e:
        return _fail(str(e).splitlines()[0])
    try:
        explorer = Explorer(world, cfg, decision=args.decision, progress=log, record_frames=not args.no_frames)
    except ValueError as e:
        return _fail(str(e).splitlines()[0])
    closed = {f for f in world.env.fixtures if st.is_open(world.world, f) is False}
    gt = ground_truth_acsg(world, explorer.perception.ids, closed)
    before = state_snapshot(world)
    t0 = time.perf_counter()
    report = explorer.explore()
    seconds = time.perf_counter() - t0
    metrics = score(explorer, gt, before, state_snapshot(world), closed, "cli", int(args.seed or 0), seconds)
    with atomic_directory(args.out) as tmp:
        explorer.graph.save(tmp / "acsg.json")
        gt.save(tmp / "ground_truth.json")
        explorer.graph.render_png(tmp / "acsg.png", dpi=int(cfg["render"]["png_dpi"]), title="ACSG")
        if explorer.frames:
            from PIL import Image

            (tmp / "frames").mkdir()
            for i, (name, rgb) in enumerate(explorer.frames):
                Image.fromarray(rgb).save(tmp / "frames" / f"{i:03d}_{name}.png")
        atomic_write_json(
            tmp / "metrics.json",
            {
                **asdict(metrics),
                "action_ratio": metrics.action_ratio,
                "found": report.found,
                "notes": report.notes,
                "decision": explorer.decision.name,
                "vision": explorer.perception.backend.name,
            },
        )
    print(
        json.dumps(
            {
                "out": str(args.out),
                "success": metrics.success,
                "ged": metrics.ged,
                "found": report.found,
                "could_not": report.failures,
                "interactions": report.interactions,
            }
        )
    )
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(explore_main(sys.argv[1:]))
