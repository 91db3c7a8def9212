"""``beast chat``, ``beast demo`` and ``beast missions``: the BEAST agent for people and for evaluation.

    beast chat [--seed 3 | --scene F.yaml] [--out DIR]      talk to the agent; :show saves the camera image
    beast demo [--out DIR]                                  the scripted session of conf/runtime/demo.yaml -> GIF/MP4 + transcript
    beast missions --make-suite suite.jsonl --per-type 30 --seed 0
    beast missions --file suite.jsonl --out DIR [--backend oracle|maskrcnn] [--fidelity fast] [--limit K] [--first-per-type K] [--resume] [--stop-after K]

Bad input (a missing bundle, a malformed mission file, an unknown backend) is one line on stderr, exit 2.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

import torch  # noqa: F401  (before MuJoCo renders with EGL: the other order segfaults here)
import torchvision.models.detection  # noqa: F401
import yaml

from sim.files import atomic_directory, atomic_write_json, atomic_write_text

DEMO_CONFIG = Path(__file__).resolve().parents[2] / "conf" / "runtime" / "demo.yaml"
PAPER_TABLE4 = Path(__file__).resolve().parents[2] / "conf" / "reference" / "paper_table4.yaml"
DEFAULT_BUNDLE = Path(os.environ.get("BEAST_ARTIFACTS", "artifacts")) / "runtime"
DEFAULT_VISION = Path(os.environ.get("BEAST_ARTIFACTS", "artifacts")) / "runtime_vision"


class AgentInputError(Exception):
    """Bad command-line input: one line, exit 2."""


def _world(args: argparse.Namespace, size: int | None = None) -> Any:
    from sim.scene import SceneError, SceneSpec
    from sim.world import World

    scene: Any = args.seed
    if getattr(args, "scene", None):
        try:
            scene = SceneSpec.load(args.scene)
        except (OSError, SceneError, ValueError) as e:
            raise AgentInputError(f"--scene {args.scene}: {e}") from None
    return World(scene, fidelity=args.fidelity, camera_size=size)


def _vision_dir(args: argparse.Namespace) -> str | None:
    """The vision weights the maskrcnn backend will load (``args.vision_dir``, set to the bundle's own
    copy when it is the default and the bundle has one); None for the oracle. A folder without a trained
    model is a one-line error."""
    in_bundle = Path(args.bundle) / "vision"
    if args.vision_dir == str(DEFAULT_VISION) and (in_bundle / "config.json").is_file():
        args.vision_dir = str(in_bundle)  # the bundle's own copy (beast-train-vision put it there)
    if args.backend != "maskrcnn":
        return None
    if not all((Path(args.vision_dir) / f).is_file() for f in ("config.json", "model.safetensors")):
        raise AgentInputError(
            f"--vision-dir {args.vision_dir} holds no trained vision model; run beast-train-vision or use --backend oracle"
        )
    return args.vision_dir


def _agent(args: argparse.Namespace, world: Any, record: bool = False) -> Any:
    from runtime.agent.agent import BeastAgent
    from train.bundle import BundleError, verify_bundle

    try:
        verify_bundle(Path(args.bundle))
    except BundleError as e:
        raise AgentInputError(str(e)) from None
    _vision_dir(args)
    return BeastAgent.build(
        world,
        bundle_dir=args.bundle,
        backend=args.backend,
        vision_dir=args.vision_dir,
        explore=not args.no_explore,
        record_frames=record,
    )


def _print_turn(turn: Any, out: Any = sys.stdout) -> None:
    for step in turn.steps:
        print(f"    [{step.action} {step.target} -> {step.status}]", file=out)
    for line in turn.says:
        print(f"  agent: {line}", file=out)


# -- chat -----------------------------------------------------------------------------------------------
def chat(args: argparse.Namespace) -> None:
    import imageio.v2 as imageio

    world = _world(args)
    agent = _agent(args, world)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    print("BEAST chat. Type an instruction; :show saves what the robot sees; :quit ends.")
    _print_turn(agent.start())
    n = 0
    while True:
        try:
            text = input("you: ")
        except EOFError:
            break
        if text.strip() in (":quit", ":q", "exit", "quit"):
            break
        if text.strip() == ":show":
            path = out / f"view_{n:03d}.png"
            imageio.imwrite(path, agent.obs.rgb)
            print(f"  (camera image saved to {path})")
            continue
        turn = agent.handle(text)
        _print_turn(turn)
        n += 1
        imageio.imwrite(out / f"turn_{n:03d}.png", agent.obs.rgb)


# -- demo -----------------------------------------------------------------------------------------------
def demo(args: argparse.Namespace) -> None:
    import imageio.v2 as imageio
    import numpy as np

    cfg = yaml.safe_load(DEMO_CONFIG.read_text())
    args.seed = cfg["seed"] if args.seed is None else args.seed
    if args.scene:
        world = _world(args, size=int(cfg["image_size"]))
    else:
        from sim.world import World

        world = World(_demo_scene(cfg, args.seed), fidelity=args.fidelity, camera_size=int(cfg["image_size"]))
    agent = _agent(args, world, record=True)
    lines, frames, turns = ["# BEAST demo", "", f"scene seed {args.seed}, vision backend {args.backend}", ""], [], []
    t0 = time.perf_counter()
    for utterance in [None, *cfg["utterances"]]:
        turn = agent.start() if utterance is None else agent.handle(utterance)
        turns.append(turn.to_json())
        lines.append(f"**user:** {utterance}" if utterance else "*(session starts)*")
        lines += [f"- `{s}`" for s in turn.steps] + [f"> {s}" for s in turn.says] + [""]
        frames += turn.frames or [agent.obs.rgb]
        if not args.quiet:
            print(f"you: {utterance}" if utterance else "(session starts)")
            _print_turn(turn)
    held = [int(cfg["hold_frames"])] * len(frames)
    video = [np.kron(f, np.ones((2, 2, 1), dtype=f.dtype)) for f, h in zip(frames, held, strict=True) for _ in range(h)]
    out = Path(args.out)
    with atomic_directory(out) as tmp:
        atomic_write_text(tmp / "transcript.md", "\n".join(lines) + "\n")
        atomic_write_json(tmp / "transcript.json", {"seed": args.seed, "turns": turns})
        try:
            imageio.mimwrite(tmp / "demo.mp4", video, fps=int(cfg["fps"]), macro_block_size=1)
            name = "demo.mp4"
        except Exception:  # noqa: BLE001  (no ffmpeg plugin: a GIF instead)
            imageio.mimwrite(tmp / "demo.gif", video, duration=1 / int(cfg["fps"]))
            name = "demo.gif"
    print(
        f"beast demo: {len(turns) - 1} utterances in {time.perf_counter() - t0:.1f} s; wrote {out / name} and {out / 'transcript.md'}"
    )


def _demo_scene(cfg: dict[str, Any], seed: int) -> Any:
    """The demo's scene: the seed's sampled scene with the objects the script talks about put in place."""
    from sim.scene import ObjectSpec, SceneSpec, sample_scene

    spec: SceneSpec = sample_scene(int(seed))
    spec.powered = bool(cfg["powered"])
    ids, empty = {x["id"] for x in cfg["objects"]}, set(cfg.get("empty", []))
    keep = [o for o in spec.objects if o.id not in ids and o.on not in empty and o.under not in ids]
    spec.objects = keep + [ObjectSpec(**o) for o in cfg["objects"]]
    spec.validate()
    return spec


# -- missions -------------------------------------------------------------------------------------------
def missions(args: argparse.Namespace) -> None:
    from runtime.agent.missions import (
        Checkpoint,
        SuiteError,
        make_suite,
        read_suite,
        run_mission,
        summarise,
        table4,
        write_suite,
    )

    if args.make_suite:
        from sim.world import World

        if args.per_type < 1:
            raise AgentInputError("--per-type must be at least 1")
        world = World(args.seed, fidelity=args.fidelity)
        rows = make_suite(
            world, args.per_type, args.seed, progress=None if args.quiet else lambda m: print(m, file=sys.stderr)
        )
        write_suite(rows, args.make_suite)
        print(f"beast missions: wrote {len(rows)} missions to {args.make_suite}")
        return
    if not args.file or not args.out:
        raise AgentInputError("give --file SUITE.jsonl --out DIR to run missions, or --make-suite F to write a suite")
    try:
        rows = read_suite(args.file)
    except SuiteError as e:
        raise AgentInputError(str(e)) from None
    if args.first_per_type < 0 or args.limit < 0 or args.stop_after < 0:
        raise AgentInputError("--first-per-type, --limit and --stop-after must be at least 0 (0: every mission)")
    if args.first_per_type:
        rows = _first_per_type(rows, args.first_per_type)
    if args.limit:
        rows = rows[: args.limit]
    out = Path(args.out)
    vision = _vision_dir(args)
    if vision:
        from train.vision.training import weights_id

        vision = str(Path(vision).resolve())
        weights = weights_id(vision)  # the checkpoint knows the weights by content, not by where they lie
    else:
        weights = None
    run = Checkpoint.describe(
        args.file,
        backend=args.backend,
        fidelity=args.fidelity,
        vision_dir=vision,
        vision=weights,
        explore=not args.no_explore,
    )
    ckpt = Checkpoint(out, run)
    if ckpt.path.is_file() and not args.resume:
        raise AgentInputError(
            f"{ckpt.path} holds the finished missions of a stopped run: "
            "pass --resume to go on from them, or delete the file to start over"
        )
    try:
        done = {r["id"]: r for r in ckpt.done()}
    except SuiteError as e:
        raise AgentInputError(str(e)) from None
    results = [done[r["id"]] for r in rows if r["id"] in done]
    todo = [r for r in rows if r["id"] not in done]
    # --stop-after: a chunk of the run; the checkpoint stays and --resume goes on with the rest
    stopping = bool(args.stop_after) and len(todo) > args.stop_after
    todo = todo[: args.stop_after] if stopping else todo
    from tqdm import tqdm

    from sim.world import World

    args.seed = 0
    world = World(0, fidelity=args.fidelity)
    factory = _agent(args, world).new_session  # one model load; every mission starts a fresh session
    if results and not args.quiet:
        print(f"beast missions: {len(results)} missions taken from {ckpt.path}, {len(todo)} to run", file=sys.stderr)
    ckpt.open(list(done.values()))  # all of them, also any outside this run's --limit
    bar = tqdm(todo, desc=f"missions ({args.backend})", unit="mission", disable=args.quiet)
    try:
        for row in bar:
            results.append(run_mission(factory, world, row))
            ckpt.add(results[-1])
            bar.set_postfix(success=f"{sum(r['success'] for r in results)}/{len(results)}")
    except KeyboardInterrupt:
        ckpt.close(remove=False)
        print(
            f"beast missions: stopped after {len(results)} of {len(rows)} missions; they are kept in {ckpt.path}, "
            "and the same command with --resume goes on from there",
            file=sys.stderr,
        )
        raise SystemExit(130) from None
    if stopping:
        ckpt.close(remove=False)
        ok = sum(r["success"] for r in results)
        print(
            f"beast missions: ran {len(todo)} (--stop-after); {len(results)} of {len(rows)} missions done, "
            f"{ok} succeeded; they are kept in {ckpt.path}, and the same command with --resume goes on"
        )
        return
    order = {r["id"]: i for i, r in enumerate(rows)}
    results.sort(key=lambda r: order[r["id"]])
    summary = summarise(results, args.backend, args.fidelity)
    paper = yaml.safe_load(PAPER_TABLE4.read_text()) if PAPER_TABLE4.is_file() else None
    table = table4([summary], paper)
    with atomic_directory(out) as tmp:
        atomic_write_json(tmp / "summary.json", summary)
        atomic_write_text(tmp / "missions.jsonl", "".join(json.dumps(r) + "\n" for r in results))
        atomic_write_text(tmp / "table4.md", table)
    ckpt.close(remove=set(done) <= set(order))  # kept while it holds missions outside this output
    print(table)
    print(f"beast missions: {summary['n']} missions, success {100 * summary['success_rate']:.1f}%; wrote {out}")


def _first_per_type(rows: list[dict], k: int) -> list[dict]:
    """The first ``k`` missions of each type, in suite order."""
    count: dict[str, int] = {}
    keep = []
    for r in rows:
        count[r["type"]] = count.get(r["type"], 0) + 1
        if count[r["type"]] <= k:
            keep.append(r)
    return keep


def build_parser(command: str) -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog=f"beast {command}", description=__doc__.splitlines()[0])
    ap.add_argument("--bundle", default=str(DEFAULT_BUNDLE), help="runtime bundle (default %(default)s)")
    ap.add_argument("--backend", choices=["oracle", "maskrcnn"], default="oracle", help="vision backend for grounding")
    ap.add_argument("--vision-dir", default=str(DEFAULT_VISION), help="maskrcnn weights (default %(default)s)")
    ap.add_argument("--fidelity", choices=["fast", "physics"], default="fast")
    ap.add_argument("--no-explore", action="store_true", help="find by viewpoints only (the paper), no scene graph")
    ap.add_argument("--quiet", action="store_true")
    if command in ("chat", "demo"):
        ap.add_argument("--seed", type=int, default=0 if command == "chat" else None, help="scene seed")
        ap.add_argument("--scene", help="a scene spec file (YAML/JSON) instead of a seed")
        ap.add_argument("--out", default=f"artifacts/{command}", help="where frames and the transcript go")
    else:
        ap.add_argument("--file", help="the mission suite to run (JSONL; see runtime/agent/missions.py)")
        ap.add_argument("--out", help="output directory: summary.json, missions.jsonl, table4.md")
        ap.add_argument("--limit", type=int, default=0, help="run only the first K missions")
        ap.add_argument(
            "--first-per-type", type=int, default=0, help="run only the first K missions of each type (0: all)"
        )
        ap.add_argument(
            "--stop-after",
            type=int,
            default=0,
            help="run at most K missions now and keep the checkpoint; --resume goes on (0: to the end)",
        )
        ap.add_argument(
            "--resume",
            action="store_true",
            help="go on from the missions a stopped run kept in .OUT.partial.jsonl (same suite and settings)",
        )
        ap.add_argument("--make-suite", metavar="F", help="write a generated suite to F instead of running one")
        ap.add_argument("--per-type", type=int, default=30, help="--make-suite: missions per mission type")
        ap.add_argument("--seed", type=int, default=0, help="--make-suite: first scene seed")
    return ap


def agent_main(command: str, argv: list[str]) -> int:
    args = build_parser(command).parse_args(argv)
    try:
        {"chat": chat, "demo": demo, "missions": missions}[command](args)
    except AgentInputError as e:
        print(f"beast {command}: error: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0
    return 0
