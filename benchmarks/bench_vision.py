"""Vision benchmark: Arena-policy and COCO metrics, colour and referring-expression accuracy, latency.

    python benchmarks/bench_vision.py --data artifacts/data/vision --checkpoint artifacts/checkpoints/vision
    python benchmarks/bench_vision.py --data /tmp/vis --max-frames 40 --ref-scenes 10     # oracle only
    python benchmarks/bench_vision.py --data D --checkpoint A --checkpoint B --views head   # side by side
    python benchmarks/bench_vision.py --data D --checkpoint A --proposals 1000 --proposals 300 --ref-scenes 0

``--proposals N`` (repeatable) runs each checkpoint with the RPN keeping N proposals after NMS
(the runtime's ``proposals`` setting; the model's own is 1,000). ``--views head`` keeps the robot's head-camera frames (the paper's kind of view), ``wrist`` the
explorer's wrist-camera ones (``wrist_scan``, ``wrist_front``, ``inspect``), ``all`` both.

Prints Markdown tables. Every figure is given for the ``oracle`` backend (ground-truth masks: the
ceiling of the grounding code) and, with ``--checkpoint``, for the trained ``maskrcnn``.
The referring-expression set is generated: a table with two cups (same-class distractors), one of
them on a plate; queries "the cup furthest from you", "the closest cup", "the left cup", "the
right cup", "the cup on the plate", answered from the world's true geometry.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402
import torchvision.models.detection  # noqa: E402, F401  (before mujoco renders: the other order segfaults here)

PAPER = {"arena_mAP": 67.29, "arena_mAR": 36.05}
WRIST_VIEWS = ("wrist_", "inspect")
QUERIES = {
    "far": "pick up the cup furthest from you",
    "near": "pick up the closest cup",
    "left": "pick up the left cup",
    "right": "pick up the right cup",
    "on": "pick up the cup on the plate",
}


def colour_accuracy(backend, frames, min_pixels: int = 15) -> tuple[float, int]:
    from eval.vision_metrics import GroundTruth, arena_resolve
    from runtime.grounding import ColourTable, detect_colour

    table = ColourTable.load()
    right = total = 0
    for fr in frames:
        known = {i: c for i, c in fr.colours.items() if c in table.names and i in fr.classes}
        if not known:
            continue
        dets = backend.detect(fr)
        gt = GroundTruth(fr.instance, fr.instance_ids, fr.classes)
        for iid, colour in known.items():
            if fr.mask_of(iid).sum() < min_pixels:
                continue
            masks = [d.mask for d in dets if d.label == fr.classes[iid] and arena_resolve(d.mask, gt)[0] == iid]
            if not masks:
                continue  # not detected: a detection miss, not a colour error
            total += 1
            right += detect_colour(fr.rgb, max(masks, key=lambda m: m.sum()), table) == colour
    return (right / total if total else float("nan")), total


def referring_set(n_scenes: int, size: int):
    """(observation, query kind, answer instance) for scenes with two cups, one on a plate."""
    from sim.scene import SceneSpec
    from sim.world import World

    world = None
    out = []
    for seed in range(n_scenes):
        # the plate's cup and the other cup at opposite ends of the table, along one axis of its
        # top or the other: depth differs (near / far) or the side does (left / right)
        a = 0.9 if seed % 4 < 2 else -0.9
        spots = ([a, 0.0], [-a, 0.0]) if seed % 2 == 0 else ([0.0, a], [0.0, -a])
        spec = SceneSpec.from_dict(
            {
                "seed": 1000 + seed,
                "fixtures": {"table": {"slot": seed % 3}},
                "objects": [
                    {"id": "plate", "on": "table", "xy": spots[0]},
                    {"id": "cup", "on": "plate"},
                    {"id": "cup_2", "on": "table", "xy": spots[1]},
                    {"id": "bowl", "on": "table"},
                ],
            }
        )
        try:
            if world is None:
                world = World(spec, camera_size=size)
            else:
                world.reset(spec)
        except Exception:  # an unplaceable draw: skip the scene
            continue
        world.execute([("goto", "table")])
        obs = world.observe(size=size)
        if not all(c in obs.visible and obs.mask_of(c).sum() >= 15 for c in ("cup", "cup_2")):
            continue
        cam = obs.T_world_cam
        pos = {c: world.d.xpos[world.env.movable_body_ids[c]].copy() for c in ("cup", "cup_2")}
        local = {c: np.linalg.inv(cam) @ np.append(p, 1.0) for c, p in pos.items()}
        dist = {c: float(np.linalg.norm(p - cam[:3, 3])) for c, p in pos.items()}
        answers = {
            "far": max(dist, key=dist.get),
            "near": min(dist, key=dist.get),
            "left": min(local, key=lambda c: local[c][0]),
            "right": max(local, key=lambda c: local[c][0]),
            "on": "cup",
        }
        plate_seen = "plate" in obs.visible and obs.mask_of("plate").sum() >= 15
        for kind, answer in answers.items():
            if kind in ("far", "near") and abs(dist["cup"] - dist["cup_2"]) < 0.1:
                continue  # about as far as each other: no single right answer
            if kind in ("left", "right") and abs(local["cup"][0] - local["cup_2"][0]) < 0.05:
                continue  # one behind the other: neither is left of the other
            if kind == "on" and not plate_seen:
                continue  # the plate is out of view: the expression cannot be resolved from this frame
            out.append((obs, kind, answer))
    return out


def referring_accuracy(grounder, items) -> tuple[float, dict[str, float]]:
    from eval.vision_metrics import GroundTruth, arena_resolve

    by_kind: dict[str, list[bool]] = {}
    cache: dict[int, list] = {}
    for obs, kind, answer in items:
        dets = cache.setdefault(id(obs), grounder.backend.detect(obs))
        res = grounder.ground(obs, "cup", QUERIES[kind], detections=dets)
        ok = False
        if res.found:
            gt = GroundTruth(obs.instance, obs.instance_ids, {})
            ok = arena_resolve(res.detection.mask, gt)[0] == answer
        by_kind.setdefault(kind, []).append(ok)
    flat = [v for vs in by_kind.values() for v in vs]
    return (float(np.mean(flat)) if flat else float("nan")), {k: float(np.mean(v)) for k, v in by_kind.items()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", required=True)
    ap.add_argument("--checkpoint", action="append", default=[], help="a trained model (repeat to compare)")
    ap.add_argument("--views", choices=["all", "head", "wrist"], default="all")
    ap.add_argument("--split", default="test")
    ap.add_argument("--max-frames", type=int, default=0)
    ap.add_argument("--ref-scenes", type=int, default=20)
    ap.add_argument("--ref-size", type=int, default=128)
    ap.add_argument("--proposals", action="append", type=int, default=[], help="RPN proposals kept (repeat to compare)")
    args = ap.parse_args()
    from train.vision.modeling_maskrcnn import proposal_count

    for n in args.proposals:
        try:
            proposal_count(n)
        except ValueError as e:
            ap.error(f"--proposals: {e}")

    from eval.vision_cli import evaluate_backend
    from runtime.grounding import Grounder, MaskRCNNBackend, OracleBackend
    from train.vision.render_dataset import load_split

    frames, classes = load_split(args.data, args.split, 0)
    if args.views != "all":
        frames = [f for f in frames if f.view.startswith(WRIST_VIEWS) == (args.views == "wrist")]
    if args.max_frames:
        frames = frames[: args.max_frames]
    backends = [("oracle", OracleBackend(classes), 0.5)]
    for ckpt in args.checkpoint:
        for n in args.proposals or [None]:
            b = MaskRCNNBackend(ckpt, "cpu", classes, proposals=n)
            name = "maskrcnn" if len(args.checkpoint) == 1 else f"maskrcnn {Path(ckpt).name}"
            name += "" if n is None else f" ({n} proposals)"
            backends.append((name, b, b.model.config.score_threshold))
    items = referring_set(args.ref_scenes, args.ref_size)
    rows = []
    for name, backend, thr in backends:
        m = evaluate_backend(backend, frames, classes, thr)
        col, n_col = colour_accuracy(backend, frames)
        ref, ref_kinds = referring_accuracy(Grounder(backend, score_threshold=thr), items)
        rows.append((name, m, col, n_col, ref, ref_kinds))
    print(f"## Vision on {len(frames)} {args.split} frames of {args.data} (views: {args.views})\n")
    print("| backend | Arena mAP | Arena mAR | artefact (% preds) | COCO mAP | COCO AP50 | COCO mAR | ms/frame |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    print(f"| paper (Arena MaskRCNN) | {PAPER['arena_mAP']} | {PAPER['arena_mAR']} | - | - | - | - | - |")
    for name, m, *_ in rows:
        a, c = m["arena"], m["coco"]
        print(
            f"| {name} | {100 * a['arena_mAP']:.2f} | {100 * a['arena_mAR']:.2f} | "
            f"{a['artefact']['count']} ({100 * a['artefact']['fraction_of_predictions']:.1f}%) | {100 * c['mAP']:.2f} | "
            f"{100 * c['mAP50']:.2f} | {100 * c['mAR']:.2f} | {m['inference_ms_per_frame']['p50']:.1f} |"
        )
    print(
        f"\n## Grounding ({len(items)} referring queries over {len({id(o) for o, _, _ in items})} generated scenes)\n"
    )
    print("| backend | colour acc (n) | referring acc | far | near | left | right | on |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for name, _, col, n_col, ref, kinds in rows:
        ks = " | ".join(f"{100 * kinds.get(k, float('nan')):.0f}" for k in QUERIES)
        print(f"| {name} | {100 * col:.1f} ({n_col}) | {100 * ref:.1f} | {ks} |")


if __name__ == "__main__":
    main()
