"""At what score does a Mask R-CNN find each object? The operating point behind the runtime's fallback.

    python benchmarks/bench_grounding_scores.py --data D --checkpoint benchmarks/weights/maskrcnn_4000
    python benchmarks/bench_grounding_scores.py --data D --checkpoint C --limit 120 --classes apple lemon mug

For every ground-truth instance of the chosen classes (at least 4 pixels) in the split's frames, the
best score among the checkpoint's detections of the same class whose mask overlaps it at IoU 0.5 or
more (0 when none does). Prints, per class, the share of instances found at or above each score: the
share at 0.5 is what the paper's threshold grounds; the lower columns are what a fallback score
(conf/runtime/vision.yaml, ``fallback_score_threshold``) would ground when no mask of the asked-for
class reaches 0.5.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections import defaultdict
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

import numpy as np  # noqa: E402

SMALL = ["apple", "bread", "cereal", "lemon", "milk", "spoon", "tape", "can", "mug"]
SCORES = (0.5, 0.25, 0.15, 0.1, 0.05)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", required=True, help="a beast-render-vision out_dir")
    ap.add_argument("--checkpoint", required=True, help="packaged weights (runtime_dir) or a checkpoint dir")
    ap.add_argument("--split", default="test")
    ap.add_argument("--limit", type=int, default=0, help="the first N frames of the split (0: all)")
    ap.add_argument("--classes", nargs="+", default=SMALL)
    ap.add_argument("--proposals", type=int, default=300, help="the runtime's proposals setting")
    args = ap.parse_args(argv)
    from eval.vision_metrics import iou
    from runtime.grounding import MaskRCNNBackend, vision_classes
    from train.vision.render_dataset import VisionDatasetError, load_split

    if not (Path(args.checkpoint) / "config.json").is_file():
        print(
            f"bench_grounding_scores: error: no config.json in {args.checkpoint}; give packaged weights",
            file=sys.stderr,
        )
        return 2
    try:
        frames, _ = load_split(args.data, args.split, args.limit)
    except (VisionDatasetError, FileNotFoundError) as e:
        print(f"bench_grounding_scores: error: {e}", file=sys.stderr)
        return 2
    backend = MaskRCNNBackend(args.checkpoint, "cpu", vision_classes(), min(SCORES), args.proposals)
    best: dict[str, list[float]] = defaultdict(list)
    for fr in frames:
        dets = backend.detect(fr)
        for inst, cls in fr.classes.items():
            if cls not in args.classes:
                continue
            m = fr.mask_of(inst)
            if m.sum() < 4:
                continue
            hits = [d.score for d in dets if d.label == cls and iou(d.mask, m) >= 0.5]
            best[cls].append(max(hits, default=0.0))
    print(f"{len(frames)} {args.split} frames of {args.data}, {args.checkpoint}, {args.proposals} proposals\n")
    print("| class | instances | " + " | ".join(f"found at >= {s}" for s in SCORES) + " |")
    print("|---|---:|" + "---:|" * len(SCORES))
    for cls in args.classes:
        v = np.asarray(best.get(cls, []))
        if v.size:
            print(f"| {cls} | {v.size} | " + " | ".join(f"{np.mean(v >= s):.2f}" for s in SCORES) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
