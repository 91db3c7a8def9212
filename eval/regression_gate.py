"""The regression gate of ``beast-report``: this run's metrics against committed reference metrics.

The reference (``eval/reference/<scale>.json``) holds the gated metrics of one run at that scale
and the hash of the ontology it was made under (``conf/ontology/*.yaml``): numbers made for
another symbolic world are not comparable, so such a file is rejected rather than compared.
Tolerances (``conf/report/tolerances.yaml``) give, per glob over the dotted metric name, the
absolute drop allowed; timings and counts are never gated. A metric in the reference that this
run does not have is a regression ("missing"), so a section that silently disappears fails too.
"""

from __future__ import annotations

import datetime as _dt
import fnmatch
import hashlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from sim.files import atomic_write_json
from sim.stage import CONF_DIR, StageError


def ontology_hash(ontology_dir: str | Path = CONF_DIR / "ontology") -> str:
    """sha256 over the names and bytes of ``conf/ontology/*.yaml``, in name order."""
    h = hashlib.sha256()
    files = sorted(Path(ontology_dir).glob("*.yaml"))
    if not files:
        raise StageError(f"{ontology_dir} has no ontology files (*.yaml)")
    for f in files:
        h.update(f.name.encode() + b"\0" + f.read_bytes() + b"\0")
    return h.hexdigest()


@dataclass
class Tolerances:
    """conf/report/tolerances.yaml."""

    default: float
    rules: dict[str, float]
    lower_is_better: list[str] = field(default_factory=list)
    ungated: list[str] = field(default_factory=list)

    @classmethod
    def load(cls, path: str | Path) -> Tolerances:
        path = Path(path)
        if not path.is_file():
            raise StageError(f"tolerances={path} does not exist")
        try:
            raw = yaml.safe_load(path.read_text()) or {}
        except yaml.YAMLError as e:
            raise StageError(f"{path}: not valid YAML ({str(e).splitlines()[0]})") from e
        unknown = set(raw) - {"default", "tolerances", "lower_is_better", "ungated"}
        if unknown:
            raise StageError(f"{path}: unknown keys {sorted(unknown)}")
        rules = raw.get("tolerances") or {}
        for name, value in [("default", raw.get("default", 0.0)), *rules.items()]:
            if isinstance(value, bool) or not isinstance(value, int | float) or value < 0:
                raise StageError(f"{path}: tolerance {name}={value!r} must be a number >= 0")
        return cls(
            float(raw.get("default", 0.0)),
            {str(k): float(v) for k, v in rules.items()},
            list(raw.get("lower_is_better") or []),
            list(raw.get("ungated") or []),
        )

    def gated(self, metric: str) -> bool:
        return not any(fnmatch.fnmatchcase(metric, g) for g in self.ungated)

    def tolerance(self, metric: str) -> float:
        for glob, tol in self.rules.items():
            if fnmatch.fnmatchcase(metric, glob):
                return tol
        return self.default

    def drop(self, metric: str, reference: float, now: float) -> float:
        """How much worse ``now`` is than ``reference`` (negative: better)."""
        if any(fnmatch.fnmatchcase(metric, g) for g in self.lower_is_better):
            return now - reference
        return reference - now


@dataclass
class GateRow:
    metric: str
    reference: float
    now: float | None
    drop: float | None
    tolerance: float

    @property
    def status(self) -> str:
        if self.now is None:
            return "missing"
        return "regressed" if self.drop is not None and self.drop > self.tolerance + 1e-9 else "ok"


@dataclass
class GateResult:
    rows: list[GateRow]
    new: list[str]  # gated metrics of this run that the reference does not have
    reference_path: str

    @property
    def failures(self) -> list[GateRow]:
        return [r for r in self.rows if r.status != "ok"]

    @property
    def passed(self) -> bool:
        return not self.failures

    def markdown(self) -> str:
        if self.passed:
            text = f"Gate passed: {len(self.rows)} metrics within tolerance of `{self.reference_path}`" + (
                f"; {len(self.new)} new metrics not in the reference (not gated)." if self.new else "."
            )
            return text
        lines = [
            f"Gate FAILED: {len(self.failures)} of {len(self.rows)} metrics regressed against `{self.reference_path}`.",
            "",
            "| metric | reference | now | drop | tolerance | status |",
            "|---|---:|---:|---:|---:|---|",
        ]
        for r in self.failures:
            now = "missing" if r.now is None else f"{r.now:.4f}"
            drop = "-" if r.drop is None else f"{r.drop:.4f}"
            lines.append(f"| {r.metric} | {r.reference:.4f} | {now} | {drop} | {r.tolerance:.4f} | {r.status} |")
        return "\n".join(lines)


def compare(reference: dict[str, float], current: dict[str, float], tol: Tolerances, path: str = "") -> GateResult:
    rows = []
    for name in sorted(reference):
        if not tol.gated(name):
            continue
        ref = float(reference[name])
        now = current.get(name)
        drop = None if now is None else tol.drop(name, ref, float(now))
        rows.append(GateRow(name, ref, None if now is None else float(now), drop, tol.tolerance(name)))
    new = sorted(k for k in current if tol.gated(k) and k not in reference)
    return GateResult(rows, new, path)


def load_reference(path: str | Path, scale: str, expected_hash: str | None = None) -> dict[str, Any]:
    """Read a reference file; a missing, malformed or foreign (scale, ontology) one is a StageError."""
    path = Path(os.path.normpath(path))
    if not path.is_file():
        raise StageError(
            f"reference_file={path} does not exist; make it with beast-report report_scale={scale} update_reference=true"
        )
    try:
        ref = json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise StageError(f"reference_file={path} is not valid JSON ({e.msg}, line {e.lineno})") from e
    if not isinstance(ref, dict) or not isinstance(ref.get("metrics"), dict) or "ontology_hash" not in ref:
        raise StageError(f'reference_file={path} needs "ontology_hash" and "metrics" (a flat name -> number map)')
    expected_hash = expected_hash or ontology_hash()
    if ref["ontology_hash"] != expected_hash:
        raise StageError(
            f"reference_file={path} was made for ontology {str(ref['ontology_hash'])[:12]}, but conf/ontology is "
            f"{expected_hash[:12]}; its numbers do not apply: rebuild it with "
            f"beast-report report_scale={scale} update_reference=true"
        )
    if ref.get("scale") not in (None, scale):
        raise StageError(
            f"reference_file={path} was made at scale {ref['scale']!r}, this run is {scale!r}; "
            f"give report_scale={ref['scale']} or another reference_file="
        )
    bad = [k for k, v in ref["metrics"].items() if isinstance(v, bool) or not isinstance(v, int | float)]
    if bad:
        raise StageError(f"reference_file={path}: metric {bad[0]} is not a number")
    return ref


def write_reference(
    path: str | Path, metrics: dict[str, float], tol: Tolerances, scale: str, header: dict[str, Any]
) -> dict[str, Any]:
    """Rewrite the reference file with this run's gated metrics (timings and counts left out)."""
    ref = {
        "scale": scale,
        "ontology_hash": ontology_hash(),
        "ontology_files": sorted(p.name for p in (CONF_DIR / "ontology").glob("*.yaml")),
        "git_commit": header.get("git_commit"),
        "created": _dt.datetime.now().isoformat(timespec="seconds"),
        "command": f"beast-report report_scale={scale} update_reference=true",
        "failed_steps": sorted(header.get("failed_steps", {})),
        "metrics": {k: v for k, v in sorted(metrics.items()) if tol.gated(k)},
    }
    atomic_write_json(path, ref)
    return ref
