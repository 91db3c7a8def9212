"""``beast-eval-vision``: evaluate a vision backend on a split of the rendered vision dataset (Hydra stage).

    beast-eval-vision                                             # maskrcnn from artifacts/checkpoints/vision, test split
    beast-eval-vision backend=oracle                              # the ground truth itself (a sanity bound)
    beast-eval-vision data_dir=/tmp/vis checkpoint_dir=/tmp/vision out=/tmp/vis_report max_frames=50

Writes ``out/metrics.json`` (Arena-policy mAP/mAR, confusion matrix, artefact count, COCO mAP/mAR,
per-class AP, Arena mAP/mAR at score thresholds 0.30-0.95, inference ms per frame), ``out/report.md``,
``out/confusion.png`` and ``out/operating_points.png`` (the threshold sweep).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig

from sim.stage import Paths, StageError, run_stage

PROG = "beast-eval-vision"
PAPER = {"arena_mAP": 67.29, "arena_mAR": 36.05}  # Table 3, Arena MaskRCNN


@dataclass
class EvalVisionConfig:
    data_dir: str = MISSING
    split: str = "test"
    backend: str = "maskrcnn"
    checkpoint_dir: str = MISSING
    out: str = MISSING
    device: str = "cpu"
    max_frames: int = 0
    score_threshold: float = -1.0  # < 0: the checkpoint's own operating point (oracle: 0.5)
    artefact_area_ratio: float = 4.0
    artefact_coverage: float = 0.5
    num_threads: int = 0
    paths: Paths = field(default_factory=Paths)


ConfigStore.instance().store(name="eval_vision_schema", node=EvalVisionConfig)


def validate(cfg: DictConfig) -> None:
    if cfg.backend not in ("maskrcnn", "oracle"):
        raise StageError(f"backend={cfg.backend}: use maskrcnn or oracle")
    if not (Path(cfg.data_dir) / "index.json").is_file():
        raise StageError(f"data_dir={cfg.data_dir} has no index.json; render it with beast-render-vision out_dir=DIR")
    if cfg.backend == "maskrcnn" and not (Path(cfg.checkpoint_dir) / "config.json").is_file():
        raise StageError(
            f"checkpoint_dir={cfg.checkpoint_dir} has no vision checkpoint; train one with beast-train-vision"
        )
    if cfg.split not in ("train", "val", "test"):
        raise StageError(f"split={cfg.split}: use train, val or test")
    out = Path(cfg.out)
    if out.exists() and not out.is_dir():
        raise StageError(f"out={out} is a file; give a directory path")


def evaluate_backend(
    backend: Any, frames: list, classes: list[str], score_threshold: float, ratio: float = 4.0, coverage: float = 0.5
) -> dict[str, Any]:
    """Run ``backend`` on every frame and compute every vision metric (Arena policy and COCO)."""
    from eval.vision_metrics import GroundTruth, arena_metrics, coco_metrics, threshold_sweep

    preds, truths, times = [], [], []
    for fr in frames:
        t0 = time.perf_counter()
        preds.append(backend.detect(fr))
        times.append(time.perf_counter() - t0)
        truths.append(GroundTruth(fr.instance, fr.instance_ids, fr.classes))
    arena = arena_metrics(preds, truths, classes, score_threshold, ratio, coverage)
    coco = coco_metrics(preds, truths, classes)
    sweep = threshold_sweep(preds, truths, classes)
    ms = np.asarray(times) * 1000
    return {
        "backend": getattr(backend, "name", type(backend).__name__),
        "frames": len(frames),
        "arena": arena,
        "coco": coco,
        "sweep": sweep,
        "inference_ms_per_frame": {
            "mean": float(ms.mean()) if ms.size else 0.0,
            "p50": float(np.median(ms)) if ms.size else 0.0,
            "p95": float(np.percentile(ms, 95)) if ms.size else 0.0,
        },
    }


def report_markdown(m: dict[str, Any]) -> str:
    from eval.vision_metrics import confusion_markdown

    a, c, t = m["arena"], m["coco"], m["inference_ms_per_frame"]
    lines = [
        f"# Vision evaluation: {m['backend']} on {m['frames']} frames ({m.get('split', '')})",
        "",
        "| metric | ours | paper (Arena MaskRCNN) |",
        "|---|---:|---:|",
        f"| Arena-policy mAP (score >= {a['score_threshold']}) | {100 * a['arena_mAP']:.2f} | {PAPER['arena_mAP']} |",
        f"| Arena-policy mAR | {100 * a['arena_mAR']:.2f} | {PAPER['arena_mAR']} |",
        f"| surface-hits-small-object artefact | {a['artefact']['count']} ({100 * a['artefact']['fraction_of_predictions']:.1f}% of predictions) | - |",
        f"| COCO mask mAP@[.5:.95] | {100 * c['mAP']:.2f} | - |",
        f"| COCO mask AP@.5 | {100 * c['mAP50']:.2f} | - |",
        f"| COCO mask mAR@[.5:.95] | {100 * c['mAR']:.2f} | - |",
        f"| inference ms/frame (mean / p50 / p95) | {t['mean']:.1f} / {t['p50']:.1f} / {t['p95']:.1f} | - |",
        "",
        "## Per class",
        "",
        "| class | Arena precision | Arena recall | COCO AP | COCO AP50 |",
        "|---|---:|---:|---:|---:|",
    ]
    for cls in a["precision"]:
        lines.append(
            f"| {cls} | {a['precision'][cls]:.2f} | {a['recall'][cls]:.2f} | "
            f"{c['per_class_AP'].get(cls, float('nan')):.2f} | {c['per_class_AP50'].get(cls, float('nan')):.2f} |"
        )
    if m.get("sweep"):
        lines += [
            "",
            "## Operating point (Arena policy against the score threshold; operating_points.png)",
            "",
            "| score threshold | Arena mAP | Arena mAR | F1 |",
            "|---:|---:|---:|---:|",
        ]
        lines += [
            f"| {r['score_threshold']:.2f} | {100 * r['arena_mAP']:.2f} | {100 * r['arena_mAR']:.2f} | {100 * r['f1']:.2f} |"
            for r in m["sweep"]
        ]
    lines += ["", "## Confusion matrix (Arena policy; rows predicted, columns resolved, row-normalised)", ""]
    lines += [confusion_markdown(a["confusion"]), "", f"Artefact: {a['artefact']['definition']}.", ""]
    return "\n".join(lines)


def evaluate_vision(cfg: DictConfig) -> dict[str, Any]:
    import torch

    from eval.vision_metrics import confusion_png, sweep_png
    from runtime.grounding import MaskRCNNBackend, OracleBackend
    from sim.files import atomic_write_json, atomic_write_text
    from train.vision.configuration_maskrcnn import ClassListMismatch
    from train.vision.render_dataset import VisionDatasetError, load_split

    if cfg.num_threads > 0:
        torch.set_num_threads(int(cfg.num_threads))
    try:
        frames, classes = load_split(cfg.data_dir, cfg.split, int(cfg.max_frames))
    except VisionDatasetError as e:
        raise StageError(str(e)) from e
    if cfg.backend == "oracle":
        backend: Any = OracleBackend(classes)
        thr = 0.5 if cfg.score_threshold < 0 else float(cfg.score_threshold)
    else:
        try:
            backend = MaskRCNNBackend(cfg.checkpoint_dir, str(cfg.device), classes)
        except ClassListMismatch as e:
            raise StageError(str(e)) from e
        thr = backend.model.config.score_threshold if cfg.score_threshold < 0 else float(cfg.score_threshold)
    metrics = evaluate_backend(backend, frames, classes, thr, cfg.artefact_area_ratio, cfg.artefact_coverage)
    metrics["split"] = cfg.split
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_json(out / "metrics.json", metrics)
    atomic_write_text(out / "report.md", report_markdown(metrics))
    confusion_png(
        metrics["arena"]["confusion"], str(out / ".confusion.png.tmp.png"), title=f"Arena policy: {metrics['backend']}"
    )
    (out / ".confusion.png.tmp.png").replace(out / "confusion.png")
    sweep_png(
        {cfg.split: metrics["sweep"]},
        str(out / ".operating_points.png.tmp.png"),
        chosen=thr,
        title=f"{metrics['backend']} on {cfg.split}: Arena policy vs. score threshold",
    )
    (out / ".operating_points.png.tmp.png").replace(out / "operating_points.png")
    a, c = metrics["arena"], metrics["coco"]
    print(
        f"{metrics['backend']} on {len(frames)} {cfg.split} frames: Arena mAP {100 * a['arena_mAP']:.2f} "
        f"mAR {100 * a['arena_mAR']:.2f} (paper {PAPER['arena_mAP']} / {PAPER['arena_mAR']}); COCO mAP "
        f"{100 * c['mAP']:.2f} mAR {100 * c['mAR']:.2f}; {metrics['inference_ms_per_frame']['mean']:.1f} ms/frame"
    )
    print(f"wrote {out}/metrics.json, report.md, confusion.png, operating_points.png")
    return metrics


def main() -> None:
    run_stage(PROG, "eval_vision", evaluate_vision, validate)


if __name__ == "__main__":
    main()
