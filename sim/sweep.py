"""Sweep summaries: after a Hydra multirun, one table of every job's overrides and metrics.

Each stage's job writes ``metrics.json`` into its Hydra output directory (``sim.stage``);
:class:`SweepSummary` (registered in conf/hydra/default.yaml) collects them when the sweep
ends and writes ``sweep_summary.md`` and ``sweep_summary.csv`` into the sweep directory.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Any

import yaml
from hydra.experimental.callback import Callback
from omegaconf import DictConfig

from sim.files import atomic_write_text


def flatten(metrics: dict[str, Any], prefix: str = "") -> dict[str, float]:
    """Numeric leaves as ``a.b.c`` keys (lists and count tables such as ``by_*`` are left out)."""
    out: dict[str, float] = {}
    for key, value in metrics.items():
        name = f"{prefix}{key}"
        if isinstance(value, bool):
            continue
        if isinstance(value, int | float):
            out[name] = value
        elif isinstance(value, dict) and not str(key).startswith("by_"):
            out.update(flatten(value, f"{name}."))
    return out


def collect(sweep_dir: Path) -> tuple[list[str], list[dict[str, Any]]]:
    rows = []
    for job in sorted((p for p in sweep_dir.iterdir() if p.is_dir() and p.name.isdigit()), key=lambda p: int(p.name)):
        overrides_file = job / ".hydra" / "overrides.yaml"
        overrides = yaml.safe_load(overrides_file.read_text()) if overrides_file.is_file() else []
        metrics_file = job / "metrics.json"
        metrics = flatten(json.loads(metrics_file.read_text())) if metrics_file.is_file() else {}
        rows.append(
            {
                "job": int(job.name),
                "overrides": " ".join(overrides or []),
                "status": "done" if metrics else "no metrics",
                **metrics,
            }
        )
    columns = ["job", "overrides", "status"]
    for row in rows:
        columns += [k for k in row if k not in columns]
    # accuracies first (what a sweep is usually read for), then the rest in the order seen
    head, rest = columns[:3], columns[3:]
    rest.sort(key=lambda k: (not k.endswith("paired_acc"), not k.endswith("loss")))
    return head + rest, rows


def render(columns: list[str], rows: list[dict[str, Any]]) -> tuple[str, str]:
    def cell(v: Any) -> str:
        return f"{v:.4g}" if isinstance(v, float) else str(v)

    md = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    md += ["| " + " | ".join(cell(r.get(c, "")) for c in columns) + " |" for r in rows]
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=columns, extrasaction="ignore")
    writer.writeheader()
    writer.writerows(rows)
    return "\n".join(md) + "\n", buf.getvalue()


class SweepSummary(Callback):
    """Writes sweep_summary.md / .csv when a multirun ends, and prints the Markdown table."""

    def __init__(self, max_columns: int = 40) -> None:
        self.max_columns = max_columns

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        sweep_dir = Path(config.hydra.sweep.dir)
        if not sweep_dir.is_dir():
            return
        columns, rows = collect(sweep_dir)
        if not rows:
            return
        md, csv_text = render(columns, rows)
        atomic_write_text(sweep_dir / "sweep_summary.csv", csv_text)
        shown = columns[: self.max_columns]
        md_short, _ = render(shown, rows)
        atomic_write_text(sweep_dir / "sweep_summary.md", md_short)
        print(f"sweep summary ({len(rows)} jobs, {sweep_dir}/sweep_summary.md and .csv):")
        print(md_short)
