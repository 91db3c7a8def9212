"""Render the predictor evaluation: Table 1 in Markdown, error analysis, PNG figures."""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

PAPER_ROW = {"trajectory_val": "trajectory"}  # our split name -> the paper's Table 1 row
ORDER = (
    "augmented",
    "compound",
    "complex",
    "none",
    "navigation",
    "unsure",
    "combinations",
    "heldout",
    "trajectory",
    "external",
)


def _pct(x: float | None) -> str:
    return "-" if x is None else f"{100 * x:.1f}"


def table1(metrics: dict[str, Any]) -> str:
    """Parallel and full-sequence accuracy per split: ours, the paper's, and the baselines (full sequence)."""
    paper = metrics.get("paper", {})
    base = metrics.get("baselines", {})
    names = list(base)
    head = (
        "| split | evaluation | action | object | paired | paper paired | "
        + " | ".join(f"{b.replace('_', ' ')} paired" for b in names)
        + " |"
    )
    lines = [head, "|" + "---|" * (6 + len(names))]
    splits = metrics["splits"]
    for split in [s for s in ORDER if s in splits] + [s for s in splits if s not in ORDER]:
        for kind in ("parallel", "full_sequence"):
            m = splits[split].get(kind)
            if not m:
                continue
            p = paper.get(PAPER_ROW.get(split, split), {}).get(kind, {}).get("paired_acc")
            row = [
                split,
                kind.replace("_", " "),
                _pct(m["action_acc"]),
                _pct(m["object_acc"]),
                f"**{_pct(m['paired_acc'])}**",
                "-" if p is None else f"{p:.1f}",
            ]
            row += [_pct(base[b].get(split, {}).get("paired_acc")) if kind == "full_sequence" else "-" for b in names]
            lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines)


def error_analysis(metrics: dict[str, Any]) -> str:
    out = []
    for split, m in metrics["splits"].items():
        if "failures" not in m:
            continue
        out.append(f"### {split}: {m['n_failures']} of {m['full_sequence']['n']} sequences wrong")
        if m["confusions"]:
            out.append(
                "Most frequent step confusions (gold action -> predicted action, count): "
                + ", ".join(f"{g} -> {p} ({c})" for g, p, c in m["confusions"])
            )
        if m["failures"]:
            out.append("")
            out.append("| instruction | gold | predicted | confidence |")
            out.append("|---|---|---|---|")
            for f in m["failures"]:
                gold = ", ".join(f"{a} {o}" for a, o in f["gold"])
                pred = ", ".join(f"{a} {o}" for a, o in f["predicted"])
                out.append(f"| {f['instruction']} | {gold} | {pred} | {f['confidence']:.3f} |")
        out.append("")
    return "\n".join(out)


def plot_split_bars(metrics: dict[str, Any], path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    splits = [s for s in ORDER if s in metrics["splits"]] + [s for s in metrics["splits"] if s not in ORDER]
    series = {"ours": [metrics["splits"][s]["full_sequence"]["paired_acc"] for s in splits]}
    for b, per in metrics.get("baselines", {}).items():
        series[b.replace("_", " ")] = [per.get(s, {}).get("paired_acc", np.nan) for s in splits]
    paper = metrics.get("paper", {})
    series["paper"] = [
        paper.get(PAPER_ROW.get(s, s), {}).get("full_sequence", {}).get("paired_acc", np.nan) / 100 for s in splits
    ]
    x = np.arange(len(splits))
    w = 0.8 / len(series)
    fig, ax = plt.subplots(figsize=(max(6, 1.2 * len(splits)), 4))
    for i, (name, vals) in enumerate(series.items()):
        ax.bar(x + i * w - 0.4 + w / 2, vals, w, label=name)
    ax.set_xticks(x, splits, rotation=20)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("full-sequence paired accuracy")
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title("Action prediction per split")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_action_confusion(raw: dict[str, Any], actions: list[str], path: Path) -> Path:
    """Position-by-position action confusion over every scored sequence (rows gold, columns predicted)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    labels = [*actions, "eos", "(none)"]
    index = {a: i for i, a in enumerate(labels)}
    counts: Counter[tuple[int, int]] = Counter()
    for r in raw.values():
        for g, p in zip(r.get("_gold", []), r.get("_pred", []), strict=True):
            ga, pa = [s[0] for s in g] + ["eos"], [s[0] for s in p] + ["eos"]
            for i in range(max(len(ga), len(pa))):
                counts[(index[ga[i] if i < len(ga) else "(none)"], index[pa[i] if i < len(pa) else "(none)"])] += 1
    m = np.zeros((len(labels), len(labels)))
    for (i, j), c in counts.items():
        m[i, j] = c
    rows = m.sum(1, keepdims=True)
    norm = np.divide(m, rows, out=np.zeros_like(m), where=rows > 0)
    fig, ax = plt.subplots(figsize=(8, 7))
    im = ax.imshow(norm, cmap="viridis", vmin=0, vmax=1)
    ax.set_xticks(range(len(labels)), labels, rotation=60, ha="right", fontsize=8)
    ax.set_yticks(range(len(labels)), labels, fontsize=8)
    ax.set_xlabel("predicted action")
    ax.set_ylabel("gold action")
    ax.set_title("Action confusion (row-normalised, full-sequence decoding)")
    fig.colorbar(im, ax=ax, fraction=0.046)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def render_report(metrics: dict[str, Any], figures: dict[str, str]) -> str:
    lines = [
        "# Action predictor evaluation",
        "",
        f"Bundle `{metrics['bundle']}`, {metrics['decode']} decoding, evaluated in {metrics['seconds']} s.",
        "",
        "## Table 1: parallel and full-sequence accuracy (percent)",
        "",
        "Parallel: teacher forced, every step (end-of-sequence included) scored on its own. Full sequence: "
        "autoregressive, a sequence counts only if every step and the length are right. Baselines are "
        "full-sequence only. `augmented` is the union of the six in-distribution validation splits.",
        "",
        table1(metrics),
        "",
    ]
    for title, rel in figures.items():
        lines += [f"![{title}]({rel})", ""]
    lines += ["## Error analysis", "", error_analysis(metrics)]
    return "\n".join(lines)
