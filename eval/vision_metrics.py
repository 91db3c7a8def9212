"""Vision metrics: the Arena object selection policy (paper Section 4.2) and COCO-style mask AP.

Arena policy. A predicted mask is resolved to the ground-truth instance with the highest IoU
(over every instance in the frame's instance map); the prediction is correct when that instance's
class is the predicted class. At the operating score threshold, per class ``c``:

* precision_c = predictions of ``c`` resolved to an instance of class ``c`` / predictions of ``c``
* recall_c = instances of ``c`` that some correct prediction resolved to / instances of ``c``

``arena_mAP`` / ``arena_mAR`` average these over the classes with ground truth in the split (a
class never predicted has precision 0): the paper's Table 3 figures. The confusion matrix (the
paper's Table 6 layout) has a row per predicted class and a column per resolved class plus
``none`` (the mask touched no instance), row-normalised.

The artefact (a large surface mask "hitting" a small object on it): a prediction resolved to an
instance of another class while it also overlaps an instance of its own class, is at least
``artefact_area_ratio`` times larger than the instance it resolved to, and covers at least
``artefact_coverage`` of it. Counted as its own figure.

COCO style. Per class, predictions over all frames ranked by score; each is matched to the unmatched
ground-truth instance of its class with the highest IoU >= t; 101-point interpolated AP, averaged
over t = 0.50:0.05:0.95; AR is the recall with every kept prediction, averaged the same way.
Classes without ground truth are left out of the means (COCO's -1). No area ranges, no crowds.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from train.vision.detection import Detection, check_mask

IOU_THRESHOLDS = np.round(np.arange(0.5, 0.951, 0.05), 2)
NONE = "none"


@dataclass
class GroundTruth:
    """One frame's ground truth: the instance map and the class of each listed instance."""

    instance: np.ndarray  # (H, W) int, indices into instance_ids, -1 none
    instance_ids: list[str]
    classes: dict[str, str]  # listed instance id -> class (instances not listed still count for IoU)

    def masks(self) -> dict[str, np.ndarray]:
        present = np.unique(self.instance[self.instance >= 0])
        return {self.instance_ids[i]: self.instance == i for i in present}


def iou(a: np.ndarray, b: np.ndarray) -> float:
    union = np.logical_or(a, b).sum()
    return float(np.logical_and(a, b).sum() / union) if union else 0.0


def arena_resolve(mask: np.ndarray, gt: GroundTruth) -> tuple[str | None, float]:
    """The instance the Arena would act on for ``mask``: highest IoU; (None, 0) when it touches none."""
    mask = check_mask(mask, gt.instance.shape)
    best, best_iou = None, 0.0
    for idx in np.unique(gt.instance[mask]):
        if idx < 0:
            continue
        v = iou(mask, gt.instance == idx)
        if v > best_iou:
            best, best_iou = gt.instance_ids[idx], v
    return best, best_iou


def _class_of(gt: GroundTruth, instance: str | None) -> str:
    if instance is None:
        return NONE
    if instance in gt.classes:
        return gt.classes[instance]
    from train.vision.classes import class_of

    return class_of(instance, sorted(set(gt.classes.values()))) or NONE


def arena_metrics(
    predictions: Sequence[Sequence[Detection]],
    truths: Sequence[GroundTruth],
    classes: list[str],
    score_threshold: float = 0.5,
    artefact_area_ratio: float = 4.0,
    artefact_coverage: float = 0.5,
) -> dict:
    """Arena-policy precision/recall per class, their means, the confusion matrix and the artefact count."""
    if len(predictions) != len(truths):
        raise ValueError(f"{len(predictions)} prediction lists for {len(truths)} frames")
    cols = list(classes) + [NONE]
    col = {c: i for i, c in enumerate(cols)}
    row = {c: i for i, c in enumerate(classes)}
    counts = np.zeros((len(classes), len(cols)), np.int64)
    n_pred = dict.fromkeys(classes, 0)
    n_correct = dict.fromkeys(classes, 0)
    n_gt = dict.fromkeys(classes, 0)
    n_found = dict.fromkeys(classes, 0)
    artefacts, kept = 0, 0
    for dets, gt in zip(predictions, truths, strict=True):
        found: set[str] = set()
        for c in gt.classes.values():
            if c in n_gt:
                n_gt[c] += 1
        for det in dets:
            if det.score < score_threshold or det.label not in row:
                continue
            kept += 1
            mask = check_mask(det.mask, gt.instance.shape)
            resolved, _ = arena_resolve(mask, gt)
            rc = _class_of(gt, resolved)
            counts[row[det.label], col.get(rc, col[NONE])] += 1
            n_pred[det.label] += 1
            if rc == det.label:
                n_correct[det.label] += 1
                found.add(resolved)
            elif resolved is not None and _is_artefact(
                mask, resolved, det.label, gt, artefact_area_ratio, artefact_coverage
            ):
                artefacts += 1
        for iid in found:
            c = gt.classes.get(iid)
            if c in n_found:
                n_found[c] += 1
    with_gt = [c for c in classes if n_gt[c] > 0]
    precision = {c: (n_correct[c] / n_pred[c] if n_pred[c] else 0.0) for c in with_gt}
    recall = {c: n_found[c] / n_gt[c] for c in with_gt}
    rows = counts.sum(1, keepdims=True)
    confusion = np.divide(counts, np.maximum(rows, 1), dtype=np.float64)
    return {
        "score_threshold": score_threshold,
        "arena_mAP": float(np.mean(list(precision.values()))) if with_gt else 0.0,
        "arena_mAR": float(np.mean(list(recall.values()))) if with_gt else 0.0,
        "precision": precision,
        "recall": recall,
        "predictions": kept,
        "confusion": {"rows": list(classes), "cols": cols, "counts": counts.tolist(), "normalised": confusion.tolist()},
        "artefact": {
            "count": artefacts,
            "fraction_of_predictions": artefacts / kept if kept else 0.0,
            "definition": (
                f"resolved to another class while overlapping its own, >= {artefact_area_ratio}x the area of "
                f"the instance it hit and covering >= {artefact_coverage:.0%} of it"
            ),
        },
    }


def threshold_sweep(
    predictions: Sequence[Sequence[Detection]],
    truths: Sequence[GroundTruth],
    classes: list[str],
    thresholds: Sequence[float] | None = None,
) -> list[dict]:
    """Arena-policy mAP, mAR and their F1 at each score threshold (the operating-point curve)."""
    if thresholds is None:
        thresholds = np.round(np.arange(0.3, 0.951, 0.05), 2)
    rows = []
    for t in thresholds:
        a = arena_metrics(predictions, truths, classes, float(t))
        p, r = a["arena_mAP"], a["arena_mAR"]
        rows.append(
            {"score_threshold": float(t), "arena_mAP": p, "arena_mAR": r, "f1": 2 * p * r / (p + r) if p + r else 0.0}
        )
    return rows


def sweep_png(sweeps: dict[str, Sequence[dict]], path: str, chosen: float | None = None, title: str = "") -> str:
    """Arena mAP / mAR / F1 against the score threshold, one line style per split (e.g. val, test)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    styles = ["-", "--", ":", "-."]
    for k, (name, sweep) in enumerate(sweeps.items()):
        t = [r["score_threshold"] for r in sweep]
        for key, colour in (("arena_mAP", "tab:blue"), ("arena_mAR", "tab:orange"), ("f1", "tab:green")):
            ax.plot(t, [100 * r[key] for r in sweep], styles[k % 4], color=colour, label=f"{key} ({name})")
    ax.axhline(67.29, color="tab:blue", lw=0.6, alpha=0.5)
    ax.axhline(36.05, color="tab:orange", lw=0.6, alpha=0.5)
    if chosen is not None:
        ax.axvline(chosen, color="k", lw=0.8, label=f"operating point {chosen:.2f}")
    ax.set_xlabel("score threshold")
    ax.set_ylabel("%")
    ax.set_title(title or "Arena policy vs. score threshold (thin lines: paper mAP / mAR)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def _is_artefact(mask: np.ndarray, resolved: str, label: str, gt: GroundTruth, ratio: float, coverage: float) -> bool:
    hit = gt.instance == gt.instance_ids.index(resolved)
    area_hit = int(hit.sum())
    if area_hit == 0 or mask.sum() < ratio * area_hit or (mask & hit).sum() < coverage * area_hit:
        return False
    own = [i for i, c in gt.classes.items() if c == label and i in gt.instance_ids]
    return any((mask & (gt.instance == gt.instance_ids.index(i))).any() for i in own)


# -- COCO style --------------------------------------------------------------------------------------
def _interpolated_ap(tp: np.ndarray, n_gt: int) -> float:
    if n_gt == 0:
        return float("nan")
    if tp.size == 0:
        return 0.0
    ctp = np.cumsum(tp)
    recall = ctp / n_gt
    precision = ctp / np.arange(1, tp.size + 1)
    precision = np.maximum.accumulate(precision[::-1])[::-1]  # monotone envelope
    points = np.linspace(0, 1, 101)
    idx = np.searchsorted(recall, points, side="left")
    return float(np.mean([precision[i] if i < precision.size else 0.0 for i in idx]))


def coco_metrics(
    predictions: Sequence[Sequence[Detection]], truths: Sequence[GroundTruth], classes: list[str], max_dets: int = 100
) -> dict:
    """COCO-style mask mAP / mAR at IoU 0.50:0.95 and per-class AP (and AP at IoU 0.5)."""
    if len(predictions) != len(truths):
        raise ValueError(f"{len(predictions)} prediction lists for {len(truths)} frames")
    per_class_ap, per_class_ap50, per_class_ar = {}, {}, {}
    # IoU tables per (frame, class): predictions x ground-truth instances
    for c in classes:
        scored: list[tuple[float, int, int]] = []  # (score, frame, prediction row)
        ious: list[np.ndarray] = []
        n_gt = 0
        for f, (dets, gt) in enumerate(zip(predictions, truths, strict=True)):
            gts = [gt.instance == gt.instance_ids.index(i) for i, k in gt.classes.items() if k == c]
            n_gt += len(gts)
            own = sorted([d for d in dets if d.label == c], key=lambda d: -d.score)[:max_dets]
            table = np.zeros((len(own), len(gts)))
            for p, d in enumerate(own):
                m = check_mask(d.mask, gt.instance.shape)
                for g, gm in enumerate(gts):
                    table[p, g] = iou(m, gm)
                scored.append((d.score, f, p))
            ious.append(table)
        if n_gt == 0:
            continue
        scored.sort(key=lambda s: -s[0])
        aps, ars = [], []
        for t in IOU_THRESHOLDS:
            taken = [np.zeros(tb.shape[1], bool) for tb in ious]
            tp = np.zeros(len(scored))
            for k, (_, f, p) in enumerate(scored):
                cand = np.where(~taken[f] & (ious[f][p] >= t - 1e-9), ious[f][p], -1.0)
                if cand.size and cand.max() >= 0:
                    taken[f][int(cand.argmax())] = True
                    tp[k] = 1
            aps.append(_interpolated_ap(tp, n_gt))
            ars.append(tp.sum() / n_gt)
        per_class_ap[c], per_class_ap50[c], per_class_ar[c] = float(np.mean(aps)), float(aps[0]), float(np.mean(ars))
    return {
        "mAP": float(np.mean(list(per_class_ap.values()))) if per_class_ap else 0.0,
        "mAP50": float(np.mean(list(per_class_ap50.values()))) if per_class_ap50 else 0.0,
        "mAR": float(np.mean(list(per_class_ar.values()))) if per_class_ar else 0.0,
        "per_class_AP": per_class_ap,
        "per_class_AP50": per_class_ap50,
        "per_class_AR": per_class_ar,
    }


def confusion_png(confusion: dict, path: str, only_active: bool = True, title: str = "Arena policy") -> str:
    """The confusion matrix as a heatmap (rows: predicted class; columns: class of the resolved instance)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    counts = np.asarray(confusion["counts"])
    norm = np.asarray(confusion["normalised"])
    rows, cols = list(confusion["rows"]), list(confusion["cols"])
    keep_r = [i for i in range(len(rows)) if counts[i].sum() > 0 or not only_active] or list(range(len(rows)))
    active_cols = set(np.nonzero(counts.sum(0))[0]) | {cols.index(rows[i]) for i in keep_r}
    keep_c = [j for j in range(len(cols)) if j in active_cols or not only_active]
    m = norm[np.ix_(keep_r, keep_c)]
    fig, ax = plt.subplots(figsize=(0.45 * len(keep_c) + 2.5, 0.4 * len(keep_r) + 2))
    im = ax.imshow(m, cmap="viridis", vmin=0, vmax=1)
    ax.set_xticks(range(len(keep_c)), [cols[j] for j in keep_c], rotation=70, fontsize=7)
    ax.set_yticks(range(len(keep_r)), [rows[i] for i in keep_r], fontsize=7)
    ax.set_xlabel("class of the instance the mask resolves to")
    ax.set_ylabel("predicted class")
    ax.set_title(title)
    if m.size <= 900:
        for i in range(m.shape[0]):
            for j in range(m.shape[1]):
                if m[i, j] >= 0.005:
                    ax.text(
                        j,
                        i,
                        f"{m[i, j]:.2f}",
                        ha="center",
                        va="center",
                        fontsize=5,
                        color="w" if m[i, j] < 0.6 else "k",
                    )
    fig.colorbar(im, ax=ax, fraction=0.03)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


def confusion_markdown(confusion: dict) -> str:
    """The Table 6 layout: predicted classes as rows, resolved classes as columns (active ones only)."""
    counts = np.asarray(confusion["counts"])
    norm = np.asarray(confusion["normalised"])
    rows, cols = confusion["rows"], confusion["cols"]
    keep_r = [i for i in range(len(rows)) if counts[i].sum() > 0]
    keep_c = sorted(set(np.nonzero(counts.sum(0))[0]) | {cols.index(rows[i]) for i in keep_r})
    lines = ["| predicted \\ resolved | " + " | ".join(cols[j] for j in keep_c) + " |"]
    lines.append("|---|" + "---:|" * len(keep_c))
    for i in keep_r:
        lines.append(f"| {rows[i]} | " + " | ".join(f"{norm[i, j]:.2f}" for j in keep_c) + " |")
    return "\n".join(lines)
