"""The sections of ``beast-report``, each built from one stage's output files.

Every builder takes the paths a stage wrote (``None`` when that stage did not run) and returns a
:class:`Section`: its Markdown, the flat metrics it contributes to ``metrics.json`` (dotted names
-> numbers, fractions in [0, 1] for rates) and the figures to copy beside the report. A missing
or unreadable output gives a section that says which command makes it; a builder never raises
for a stage's absence.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ACCURACIES = ("action_acc", "object_acc", "paired_acc")


@dataclass
class Section:
    title: str
    body: str
    metrics: dict[str, float] = field(default_factory=dict)
    figures: dict[str, Path] = field(default_factory=dict)  # file name in the report -> source file
    summary: bool = True  # printed to stdout at the end of the run

    def markdown(self) -> str:
        return f"## {self.title}\n\n{self.body.rstrip()}\n"


def missing(title: str, what: str, how: str) -> Section:
    how = "\n".join(dict.fromkeys(how.splitlines()))  # the commands of several backends share lines
    return Section(title, f"**Not available:** {what}. Make it with:\n\n```\n{how}\n```\n")


def _one_line(how: str) -> str:
    """A multi-line "make it with" text as one line of inline code spans (for list items and notes)."""
    return "; ".join(f"`{ln.strip()}`" for ln in dict.fromkeys(how.splitlines()) if ln.strip())


def _read_json(path: Path | None) -> Any:
    if path is None or not path.is_file():
        return None
    try:
        return json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError):
        return None


def _pct(x: float | None, digits: int = 1) -> str:
    return "-" if x is None else f"{100 * x:.{digits}f}"


# -- Table 1 ------------------------------------------------------------------------------------------
def table1_section(eval_dir: Path | None, how: str) -> Section:
    from eval.report import table1

    title = "Table 1: action prediction, parallel and full-sequence accuracy (percent)"
    m = _read_json(eval_dir / "metrics.json") if eval_dir else None
    if not m or "splits" not in m:
        where = f"{eval_dir}/metrics.json is missing or unreadable" if eval_dir else "no beast-eval output"
        return missing(title, where, how)
    metrics: dict[str, float] = {}
    for split, s in m["splits"].items():
        for kind in ("parallel", "full_sequence"):
            for k in ACCURACIES:
                if s.get(kind) and k in s[kind]:
                    metrics[f"predictor.{split}.{kind}.{k}"] = float(s[kind][k])
    for base, per in m.get("baselines", {}).items():
        for split, s in per.items():
            for k in ACCURACIES:
                if k in s:
                    metrics[f"baselines.{base}.{split}.{k}"] = float(s[k])
    counts = ", ".join(f"{s} {v['full_sequence']['n']}" for s, v in m["splits"].items() if v.get("full_sequence"))
    body = [
        f"From `{eval_dir}` (bundle `{m.get('bundle', '?')}`, {m.get('decode', 'greedy')} decoding). "
        "Ours in bold beside the paper's paired accuracy and the two baselines (full sequence only). "
        f"Examples per split: {counts}.",
        "",
        table1(m),
        "",
    ]
    figures = {}
    for name, caption in (
        ("splits.png", "full-sequence accuracy per split"),
        ("action_confusion.png", "action confusion"),
    ):
        if (eval_dir / name).is_file():
            figures[f"table1_{name}"] = eval_dir / name
            body += [f"![{caption}](table1_{name})", ""]
    return Section(title, "\n".join(body), metrics, figures)


# -- Table 2 ------------------------------------------------------------------------------------------
def qualitative_section(rows: list[dict[str, Any]] | None, how: str, what: str = "") -> Section:
    title = "Table 2: the predictor on tricky instructions"
    if not rows:
        return missing(title, what or "no predictor output on the instruction list", how)
    lines = [
        "The fixed list in `conf/report/instructions.yaml`; `expected` is the label the augmentation recipes give.",
        "",
        "| kind | instruction | predicted | expected | confidence | match |",
        "|---|---|---|---|---:|---|",
    ]
    right = 0
    for r in rows:
        pred = [list(a) for a in r.get("actions", [])]
        ok = pred == [list(a) for a in r["expected"]]
        right += ok
        seq = ", ".join(f"{a} {o}" for a, o in pred) or "-"
        exp = ", ".join(f"{a} {o}" for a, o in r["expected"])
        lines.append(
            f"| {r['kind']} | {r['text']} | {seq} | {exp} | {r.get('confidence', 0.0):.3f} | {'yes' if ok else '**no**'} |"
        )
    lines += ["", f"{right} of {len(rows)} as expected."]
    return Section(title, "\n".join(lines), {"qualitative.paired_acc": right / len(rows)})


# -- Tables 3 and 6 -----------------------------------------------------------------------------------
def vision_section(
    evals: dict[str, Path | None],
    how: dict[str, str],
    render_summary: Path | None,
    train_metrics: Path | None,
    weights: str = "",
) -> Section:
    """``weights``: the committed detector evaluated (``scale.vision.weights``), when not trained in this run."""
    from eval.vision_cli import PAPER
    from eval.vision_metrics import confusion_markdown

    title = "Tables 3 and 6: vision, Arena-policy mAP/mAR and confusion"
    loaded = {b: _read_json(d / "metrics.json") if d else None for b, d in evals.items()}
    if not any(loaded.values()):
        return missing(title, "no beast-eval-vision output", "\n".join(how.values()))
    metrics: dict[str, float] = {}
    for b, m in loaded.items():
        if not m:
            continue
        a, c = m["arena"], m["coco"]
        metrics.update(
            {
                f"vision.{b}.arena_mAP": float(a["arena_mAP"]),
                f"vision.{b}.arena_mAR": float(a["arena_mAR"]),
                f"vision.{b}.coco_mAP": float(c["mAP"]),
                f"vision.{b}.coco_mAP50": float(c["mAP50"]),
                f"vision.{b}.coco_mAR": float(c["mAR"]),
                f"vision.{b}.inference_ms_mean": float(m["inference_ms_per_frame"]["mean"]),
            }
        )
    names = {"maskrcnn": "learned (Mask R-CNN)", "oracle": "oracle (ground truth)"}
    backends = list(loaded)
    rows = [
        ("Arena-policy mAP", "arena_mAP", PAPER["arena_mAP"]),
        ("Arena-policy mAR", "arena_mAR", PAPER["arena_mAR"]),
        ("COCO mask mAP@[.5:.95]", "coco_mAP", None),
        ("COCO mask AP@.5", "coco_mAP50", None),
        ("COCO mask mAR@[.5:.95]", "coco_mAR", None),
    ]
    lines = [
        "| metric | " + " | ".join(names.get(b, b) for b in backends) + " | paper (Arena MaskRCNN) |",
        "|---|" + "---:|" * (len(backends) + 1),
    ]
    for label, key, paper in rows:
        vals = [_pct(metrics.get(f"vision.{b}.{key}"), 2) for b in backends]
        lines.append(f"| {label} | " + " | ".join(vals) + f" | {'-' if paper is None else paper} |")
    vals = [f"{loaded[b]['frames']}" if loaded[b] else "-" for b in backends]
    lines.append("| test frames | " + " | ".join(vals) + " | - |")
    vals = [f"{metrics[f'vision.{b}.inference_ms_mean']:.1f}" if loaded[b] else "-" for b in backends]
    lines.append("| inference ms/frame (mean) | " + " | ".join(vals) + " | - |")
    notes = []
    summary = _read_json(render_summary)
    if summary:
        sc, fr = summary["scenes"], summary["frames"]
        notes.append(
            f"Data: {sum(sc.values())} rendered scenes ({sc.get('train', 0)}/{sc.get('val', 0)}/{sc.get('test', 0)} "
            f"train/val/test), {fr.get('train', 0)}/{fr.get('val', 0)}/{fr.get('test', 0)} frames."
        )
    tm = _read_json(train_metrics)
    if tm:
        state = "finished" if tm.get("finished") else "stopped early (time limit)"
        notes.append(
            (f"Weights: the committed `{weights}` (not trained in this run): " if weights else "")
            + f"Mask R-CNN trained from scratch for {tm.get('steps')} of {tm.get('steps_planned')} steps ({state}) on "
            f"{tm.get('train_frames')} frames in {tm.get('train_seconds')} s, final loss {tm.get('final_loss')}."
        )
    for b in backends:
        if not loaded[b]:
            notes.append(f"No `{b}` evaluation: {_one_line(how.get(b, ''))}.")
    body = [*lines, "", *notes, ""]
    figures = {}
    for b in backends:
        d = evals[b]
        if loaded[b] and d is not None and (d / "confusion.png").is_file():
            figures[f"confusion_{b}.png"] = d / "confusion.png"
            body += [f"![Table 6 layout, {names.get(b, b)}: rows predicted, columns resolved](confusion_{b}.png)", ""]
    learned = loaded.get("maskrcnn")
    if learned and learned["arena"].get("predictions", 0) > 0:
        body += [
            "Table 6 for the learned model (rows predicted class, columns the class the mask resolves to, "
            "row-normalised):",
            "",
            confusion_markdown(learned["arena"]["confusion"]),
            "",
        ]
    elif learned:
        body += ["The learned model kept no prediction above its score threshold: its confusion matrix is empty.", ""]
    return Section(title, "\n".join(body), metrics, figures)


# -- Table 4 ------------------------------------------------------------------------------------------
def missions_section(
    runs: dict[str, Path | None], how: dict[str, str], paper: dict[str, float], figure: Path
) -> Section:
    title = "Table 4: mission success per mission type"
    loaded = {b: _read_json(d / "summary.json") if d else None for b, d in runs.items()}
    paper_line = (
        f"Paper (offline, overall): BEAST {paper.get('beast', 0):.2f}%, Arena VL baseline "
        f"{paper.get('arena_vl_baseline', 0):.2f}%."
    )
    if not any(loaded.values()):
        return missing(title, "no `beast missions` summary", "\n".join(how.values()) + "\n# " + paper_line)
    metrics: dict[str, float] = {}
    types: list[str] = []
    for b, s in loaded.items():
        if not s:
            continue
        metrics[f"missions.{b}.success_rate"] = float(s["success_rate"])
        for t, v in s.get("by_type", {}).items():
            metrics[f"missions.{b}.by_type.{t}.rate"] = float(v["rate"])
            if t not in types:
                types.append(t)
        for k, v in (s.get("timing") or {}).items():
            if isinstance(v, int | float):
                metrics[f"missions.{b}.timing.{k}"] = float(v)
    names = {"oracle": "oracle vision", "maskrcnn": "learned vision (Mask R-CNN)"}
    backends = list(loaded)
    lines = [
        "| mission type | n | " + " | ".join(names.get(b, b) for b in backends) + " |",
        "|---|---:|" + "---:|" * len(backends),
    ]
    for t in types:
        n = next((s["by_type"][t]["n"] for s in loaded.values() if s and t in s.get("by_type", {})), "-")
        vals = [_pct(metrics.get(f"missions.{b}.by_type.{t}.rate")) for b in backends]
        lines.append(f"| {t} | {n} | " + " | ".join(vals) + " |")
    n_all = next((s["n"] for s in loaded.values() if s), "-")
    vals = [f"**{_pct(metrics.get(f'missions.{b}.success_rate'))}**" for b in backends]
    lines.append(f"| **overall** | {n_all} | " + " | ".join(vals) + " |")
    body = [
        *lines,
        "",
        paper_line
        + " Ours in percent, fidelity "
        + str(next(s for s in loaded.values() if s).get("fidelity", "?"))
        + ".",
        "",
    ]
    for b in backends:
        s = loaded[b]
        if s and s.get("timing"):
            t = s["timing"]
            body.append(
                f"- {names.get(b, b)}: {t.get('mission_s_mean', 0):.1f} s per mission (parse "
                f"{t.get('parse_ms_mean', 0):.0f} ms, ground {t.get('ground_ms_mean', 0):.0f} ms, execute "
                f"{t.get('execute_ms_mean', 0):.0f} ms)"
            )
        elif not s:
            body.append(f"- no {names.get(b, b)} run: {_one_line(how.get(b, ''))}")
    body.append("")
    if types:
        _mission_bars(types, backends, metrics, names, figure)
        body += [f"![mission success per type]({figure.name})", ""]
        return Section(title, "\n".join(body), metrics, {figure.name: figure})
    return Section(title, "\n".join(body), metrics)


def _mission_bars(types: list[str], backends: list[str], metrics: dict[str, float], names: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    x = np.arange(len(types))
    w = 0.8 / max(len(backends), 1)
    fig, ax = plt.subplots(figsize=(max(6, 0.7 * len(types)), 4))
    for i, b in enumerate(backends):
        vals = [metrics.get(f"missions.{b}.by_type.{t}.rate", np.nan) for t in types]
        ax.bar(x + i * w - 0.4 + w / 2, vals, w, label=names.get(b, b))
    ax.set_xticks(x, types, rotation=40, ha="right", fontsize=8)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("success rate")
    ax.legend(fontsize=8)
    ax.set_title("Missions: success per type")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


# -- exploration --------------------------------------------------------------------------------------
def exploration_section(result_json: Path | None, acsg_png: Path | None, how: str, acsg_how: str) -> Section:
    import logging

    logging.getLogger("robosuite_logs").disabled = True  # its import-time warnings are not the report's
    logging.getLogger("OpenGL").setLevel(logging.WARNING)
    from runtime.explore.metrics import markdown_tables

    title = "RoboEXP exploration suites (oracle vision)"
    result = _read_json(result_json)
    if not result:
        return missing(title, f"{result_json} is missing or unreadable" if result_json else "no exploration run", how)
    metrics: dict[str, float] = {}
    sizes = set()
    for suite, by_method in result.items():
        if suite == "scenes":
            continue
        for method, s in by_method.items():
            sizes.add(s.get("n"))
            for k, v in s.items():
                if k != "n" and isinstance(v, int | float):
                    metrics[f"exploration.{suite}.{method}.{k}"] = float(v)
    body = [
        f"{'/'.join(str(n) for n in sorted(x for x in sizes if x is not None))} seeded scenes per suite. Success: final "
        "ACSG equals the ground truth; recovery: hidden objects found, fixtures and objects back as they were; "
        "unexplored: closed space never looked into; GED: graph edit distance to the ground truth; "
        "actions/minimum: interactions over the fewest needed.",
        "",
        markdown_tables(result),
    ]
    figures = {}
    if acsg_png is not None and acsg_png.is_file():
        figures["acsg.png"] = acsg_png
        body += ["![the action-conditioned scene graph of one explored scene](acsg.png)", ""]
    else:
        body += [f"No rendered ACSG: `{acsg_how}`.", ""]
    return Section(title, "\n".join(body), metrics, figures)


# -- performance --------------------------------------------------------------------------------------
PERFORMANCE_NAMES = {
    "parse latency p50 (ms)": "performance.parse_latency_p50_ms",
    "parse latency p95 (ms)": "performance.parse_latency_p95_ms",
    "batch throughput (instructions/s, batch 256)": "performance.batch_throughput_per_s",
    "training throughput, cached encoder (examples/s)": "performance.train_throughput_cached_per_s",
    "training throughput, encoder in the loop (examples/s)": "performance.train_throughput_live_per_s",
}


def performance_section(perf_json: Path | None, how: str) -> Section:
    title = "Performance (re-measured)"
    perf = _read_json(perf_json)
    if not perf or "rows" not in perf:
        return missing(title, f"{perf_json} is missing or unreadable" if perf_json else "no measurement", how)
    machine = perf.get("machine", "?")
    lines = [
        f"`{perf.get('command', 'benchmarks/bench_predictor.py')}`, the figures of docs/BENCHMARKS.md.",
        "",
        "| measure | value | machine |",
        "|---|---:|---|",
    ]
    metrics = {}
    order = [k for k in PERFORMANCE_NAMES if k in perf["rows"]] + [
        k for k in perf["rows"] if k not in PERFORMANCE_NAMES
    ]
    for label in order:
        value = perf["rows"][label]
        lines.append(f"| {label} | {value} | {machine} |")
        try:
            metrics[PERFORMANCE_NAMES.get(label, "performance." + label)] = float(value)
        except (TypeError, ValueError):
            pass
    return Section(title, "\n".join(lines) + "\n", metrics)
