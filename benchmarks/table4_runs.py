"""Table 4 at scale, run type by type and resumable across sessions, with its results kept in the repository.

    python benchmarks/table4_runs.py run --out benchmarks/results/physics_oracle --fidelity physics \\
        [--backend oracle] [--vision-dir DIR] [--types pickup_deliver ...] [--per-type 30] [--seed 5000] [--first N]
    python benchmarks/table4_runs.py table --out benchmarks/results/physics_oracle [--out OTHER ...] [--common]
        [--failures] [--classes]

``run`` generates the suite (``beast missions --make-suite``: the same seeds give the same file, so it
is not kept; the checkpoint's content hash catches a suite that changed) and runs it one mission
type at a time with ``beast missions --resume``: each type's finished missions are appended to
``OUT/.<type>.partial.jsonl`` as they end, and a complete type is written to ``OUT/<type>/``
(summary.json, missions.jsonl, table4.md). A type that is complete is skipped, a partial one goes on
where it stopped. ``--first N`` runs each type only until its first N missions are done (``beast
missions --stop-after``; a later ``run`` goes on): a first pass over every type, then the rest. A physics mission takes 85-110 s on one core, so 30 missions of 12 types are about
10 h: commit OUT now and then, and a later session (a new machine, a new checkout) goes on from it.
``OUT/run.json`` holds the settings (another backend, fidelity or suite into the same OUT is refused);
``OUT/runs.jsonl`` says which commit and which runtime bundle ran which missions, so a table that
mixes commits says so.

``table`` prints per type how many missions have run, how many succeeded, the mean wall time, and
the failed steps by status, for one or more OUT directories side by side with the paper's numbers
(``--common``: per type only the missions that every OUT has run, for a like-for-like comparison).
``--failures`` lists each failed mission's failed steps; ``--classes`` groups the failed missions by
what ended them (the last failed step, its numbers and instance suffixes blanked), largest first.
A type not yet complete is "running" while a ``run`` on this machine is at it (its process is
alive; ``suites/<type>.running`` says which), else "stopped".
"""

from __future__ import annotations

import argparse
import datetime
import hashlib
import json
import os
import re
import socket
import subprocess
import sys
from collections import Counter
from pathlib import Path
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import yaml  # noqa: E402

from runtime.agent.missions import (  # noqa: E402
    MISSION_TYPES,
    PAPER_NAMES,
    Checkpoint,
    SuiteError,
    read_suite,
    write_suite,
)
from sim.skills import OK  # noqa: E402

PAPER_TABLE4 = ROOT / "conf" / "reference" / "paper_table4.yaml"


def finished(out: Path, mtype: str) -> tuple[list[dict[str, Any]], bool]:
    """The missions of ``mtype`` that have run under ``out``, and whether the type is complete."""
    done = out / mtype / "missions.jsonl"
    if done.is_file():
        return [json.loads(x) for x in done.read_text().splitlines() if x.strip()], True
    part = Checkpoint(out / mtype, {}).path
    return (Checkpoint.read(part)[1] if part.is_file() else []), False


def _git(*args: str) -> str:
    r = subprocess.run(["git", *args], cwd=ROOT, capture_output=True, text=True)
    return r.stdout.strip() if r.returncode == 0 else "unknown"


def bundle_id(bundle: Path) -> str:
    """A short content hash of the runtime bundle (a retrained predictor is another bundle)."""
    h = hashlib.sha256()
    for f in sorted(p for p in bundle.rglob("*") if p.is_file() and "vision" not in p.relative_to(bundle).parts):
        h.update(str(f.relative_to(bundle)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def suites(out: Path, per_type: int, seed: int) -> Path:
    """OUT/suites/<type>.jsonl, split from one generated suite (the seeds depend on every type's place)."""
    from runtime.agent.missions import make_suite
    from sim.world import World

    sdir = out / "suites"
    if all((sdir / f"{t}.jsonl").is_file() for t in MISSION_TYPES):
        return sdir
    print(f"table4_runs: generating the suite ({per_type} per type, seeds from {seed})", file=sys.stderr)
    rows = make_suite(World(0), per_type, seed=seed, progress=lambda m: print(f"  {m}", file=sys.stderr))
    for t in MISSION_TYPES:
        write_suite([r for r in rows if r["type"] == t], sdir / f"{t}.jsonl")
    (sdir / ".gitignore").write_text("*\n")  # regenerated on demand; the checkpoints hold their hashes
    return sdir


def run(args: argparse.Namespace) -> int:
    from runtime.cli import main as beast

    out = Path(args.out)
    bundle = Path(args.bundle)
    if not bundle.is_dir():
        print(
            f"table4_runs: error: no runtime bundle at {bundle}; run `beast-pipeline` (make demo) first",
            file=sys.stderr,
        )
        return 2
    types = args.types or list(MISSION_TYPES)
    bad = [t for t in types if t not in MISSION_TYPES]
    if bad:
        print(
            f"table4_runs: error: unknown mission type {bad[0]!r}; choose from {', '.join(MISSION_TYPES)}",
            file=sys.stderr,
        )
        return 2
    if args.first < 0:
        print(f"table4_runs: error: --first must be at least 0 (0: every mission), got {args.first}", file=sys.stderr)
        return 2
    settings = {"backend": args.backend, "fidelity": args.fidelity, "per_type": args.per_type, "seed": args.seed}
    settings["vision"] = Path(args.vision_dir).name if args.vision_dir else None
    have = json.loads((out / "run.json").read_text()) if (out / "run.json").is_file() else None
    if have is not None and have != settings:
        k = sorted(k for k in settings if have.get(k) != settings[k])[0]
        print(
            f"table4_runs: error: {out} holds a run with {k}={have.get(k)!r}, not {settings[k]!r}; "
            "use another --out, or the same settings",
            file=sys.stderr,
        )
        return 2
    out.mkdir(parents=True, exist_ok=True)
    (out / "run.json").write_text(json.dumps(settings, indent=1) + "\n")
    sdir = suites(out, args.per_type, args.seed)
    logged = _runs(out)
    for t in types:
        rows, complete = finished(out, t)
        sha = hashlib.sha256((sdir / f"{t}.jsonl").read_bytes()).hexdigest()
        ran = {r.get("suite_sha256") for r in logged if r["type"] == t} - {None}
        if ran and ran != {sha}:  # the world or the mission sampler changed since: these are other missions
            print(
                f"table4_runs: error: the {t} missions in {out} are from another suite than the one generated now "
                "(the scene or mission sampler changed); run into a new --out",
                file=sys.stderr,
            )
            return 2
        if complete:
            print(f"table4_runs: {t} is complete ({len(rows)} missions); skipped", file=sys.stderr)
            continue
        n = len(read_suite(sdir / f"{t}.jsonl"))
        if args.first and len(rows) >= args.first:
            print(f"table4_runs: {t} has {len(rows)} of {n} missions (--first {args.first}); skipped", file=sys.stderr)
            continue
        log = {
            "type": t,
            "started": datetime.datetime.now().isoformat(timespec="seconds"),
            "missions_before": len(rows),
            "of": n,
            "commit": _git("rev-parse", "--short", "HEAD"),
            "dirty": bool(_git("status", "--porcelain", "--untracked-files=no")),
            "bundle": bundle_id(bundle),
            "suite_sha256": sha,
        }
        with (out / "runs.jsonl").open("a") as fh:
            fh.write(json.dumps(log) + "\n")
        argv = ["missions", "--file", str(sdir / f"{t}.jsonl"), "--out", str(out / t), "--resume"]
        argv += ["--backend", args.backend, "--fidelity", args.fidelity, "--bundle", str(bundle)]
        if args.vision_dir:
            argv += ["--vision-dir", args.vision_dir]
        if args.first:
            argv += ["--stop-after", str(args.first - len(rows))]
        what = f"up to {args.first}" if args.first else "the rest"
        print(f"table4_runs: {t}: {len(rows)} of {n} missions done, running {what}", file=sys.stderr)
        mark = sdir / f"{t}.running"  # in the git-ignored suites folder: `table` tells running from stopped
        mark.write_text(json.dumps({"pid": os.getpid(), "host": socket.gethostname()}))
        try:
            beast(argv)
        except SystemExit as e:  # the CLI exits; 0 is a finished type, anything else stops the run
            if e.code not in (0, None):
                return int(e.code) if isinstance(e.code, int) else 2
        finally:
            mark.unlink(missing_ok=True)
    return 0


def _running(out: Path, t: str) -> bool:
    """Whether a `run` on this machine is running type ``t`` into ``out`` now (its process is alive)."""
    try:
        mark = json.loads((out / "suites" / f"{t}.running").read_text())
        if mark.get("host") != socket.gethostname():
            return False
        os.kill(int(mark["pid"]), 0)
    except (OSError, ValueError, KeyError, TypeError):  # no mark, a damaged one, or its process is gone
        return False
    return True


def failure_class(mission: dict[str, Any]) -> str:
    """What ended a failed mission: its last failed step as "action: Status (message)", with the
    message's numbers as ``#`` and instance suffixes dropped, so that like failures group together."""
    bad = [
        s for turn in mission.get("transcript", []) for s in turn.get("steps", []) if s.get("status") not in (None, OK)
    ]
    if not bad:
        return f"no failed step, unmet {mission.get('unmet', [])[:1]}"
    s = bad[-1]
    # the suffixes first: blanked to "#" first, "cup_2" would stay "cup_#"
    msg = re.sub(r"[-+]?\d+(\.\d+)?", "#", re.sub(r"_\d+\b", "", s.get("message", "")))
    return f"{s.get('action', '?')}: {s['status']} ({msg})"


def _runs(out: Path) -> list[dict[str, Any]]:
    """The parts of the run in ``out`` (runs.jsonl: type, commit, bundle, suite_sha256), oldest first."""
    f = out / "runs.jsonl"
    return [json.loads(x) for x in f.read_text().splitlines() if x.strip()] if f.is_file() else []


def table(args: argparse.Namespace) -> int:
    outs = [Path(o) for o in args.out]
    missing = [o for o in outs if not o.is_dir()]
    if missing:
        print(
            f"table4_runs: error: {missing[0]} does not exist; run `table4_runs.py run --out {missing[0]}` first",
            file=sys.stderr,
        )
        return 2
    paper = yaml.safe_load(PAPER_TABLE4.read_text()) if PAPER_TABLE4.is_file() else {}
    head = "| Mission type | " + " | ".join(o.name for o in outs) + " | BEAST (paper) | VL w/ QA (paper) |"
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    totals = [[0, 0, 0.0] for _ in outs]
    fails: list[Counter] = [Counter() for _ in outs]
    # per directory: mission type -> the sha256 of the suite its missions came from
    suite_shas = [{r["type"]: r["suite_sha256"] for r in _runs(o) if r.get("suite_sha256")} for o in outs]
    for t in MISSION_TYPES:
        cells = []
        runs = [finished(o, t) for o in outs]
        # --common: only the missions every directory has run (the same suite, so the same missions)
        common = set.intersection(*({r["id"] for r in rows} for rows, _ in runs)) if args.common else None
        if common and len({sha.get(t) for sha in suite_shas} - {None}) > 1:
            print(
                f"table4_runs: error: --common: the {t} missions of {', '.join(map(str, outs))} are from "
                "different suites (runs.jsonl suite_sha256), so the same id is not the same mission",
                file=sys.stderr,
            )
            return 2
        for i, o in enumerate(outs):
            rows, complete = runs[i]
            if common is not None:
                rows = [r for r in rows if r["id"] in common]
            if not rows:
                cells.append("-")
                continue
            ok = sum(r["success"] for r in rows)
            totals[i][0] += ok
            totals[i][1] += len(rows)
            totals[i][2] += sum(r["seconds"] for r in rows)
            for r in rows:
                if not r["success"]:
                    for turn in r.get("transcript", []):
                        for step in turn.get("steps", []):
                            if step.get("status") not in (None, OK):
                                fails[i][f"{step.get('action', '?')} {step['status']}"] += 1
            state = "" if complete else ", running" if _running(o, t) else ", stopped"
            cells.append(f"{100 * ok / len(rows):.1f} ({ok}/{len(rows)}){state}")
        p = (paper.get("by_type") or {}).get(PAPER_NAMES[t] or "", {})
        lines.append(f"| {t} | " + " | ".join(cells) + f" | {p.get('beast', '-')} | {p.get('vl_qa', '-')} |")
    cells = [f"**{100 * ok / n:.1f}** ({ok}/{n})" if n else "-" for ok, n, _ in totals]
    lines.append(
        f"| Overall | {' | '.join(cells)} | {paper.get('beast', '-')} | {paper.get('arena_vl_baseline', '-')} |"
    )
    print("\n".join(lines))
    for o, (_ok, n, secs), f in zip(outs, totals, fails, strict=True):
        if n:
            print(f"\n{o.name}: {n} missions, {secs / n:.1f} s per mission")
            runs = _runs(o)
            commits = sorted({f"{r['commit']}{'+dirty' if r['dirty'] else ''} (bundle {r['bundle']})" for r in runs})
            if commits:
                print(f"  ran at: {', '.join(commits)}")
            if f:
                print("  failed steps in failed missions: " + ", ".join(f"{k} x{v}" for k, v in f.most_common(8)))
    if args.classes:
        for o in outs:
            groups: dict[str, list[str]] = {}
            for t in MISSION_TYPES:
                for r in finished(o, t)[0]:
                    if not r["success"]:
                        groups.setdefault(failure_class(r), []).append(r["id"])
            n = sum(len(v) for v in groups.values())
            print(f"\n## {o.name}: what ended the {n} failed missions\n")
            for k, ids in sorted(groups.items(), key=lambda kv: (-len(kv[1]), kv[0])):
                more = f" (+{len(ids) - 4})" if len(ids) > 4 else ""
                print(f"- {len(ids)} x {k}: {', '.join(ids[:4])}{more}")
    if args.failures:
        for o in outs:
            print(f"\n## {o.name}: failed missions\n")
            for t in MISSION_TYPES:
                for r in finished(o, t)[0]:
                    if not r["success"]:
                        print(f"- {r['id']} ({r['seconds']:.0f} s; unmet {r['unmet']}):")
                        for turn in r.get("transcript", []):
                            bad = [s for s in turn.get("steps", []) if s.get("status") not in (None, OK)]
                            for s in bad:
                                print(
                                    f'  - "{turn["utterance"]}": {s["action"]} {s["target"]}: {s["status"]} {s.get("message", "")}'
                                )
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="run (or go on with) the suite, type by type")
    r.add_argument("--out", required=True, help="results directory (commit it to keep the results)")
    r.add_argument("--backend", choices=["oracle", "maskrcnn"], default="oracle")
    r.add_argument("--fidelity", choices=["fast", "physics"], default="physics")
    r.add_argument("--vision-dir", help="maskrcnn weights")
    r.add_argument("--bundle", default=str(ROOT / "artifacts" / "runtime"), help="runtime bundle")
    r.add_argument("--types", nargs="+", help="mission types, in this order (default: all)")
    r.add_argument("--per-type", type=int, default=30)
    r.add_argument("--seed", type=int, default=5000)
    r.add_argument("--first", type=int, default=0, help="run each type up to its first N missions (0: all)")
    t = sub.add_parser("table", help="print what has run so far")
    t.add_argument("--out", nargs="+", required=True, help="results directories, one column each")
    t.add_argument("--failures", action="store_true", help="also list each failed mission's failed steps")
    t.add_argument("--classes", action="store_true", help="also group the failed missions by what ended them")
    t.add_argument("--common", action="store_true", help="count only the missions every --out has run")
    args = ap.parse_args(argv)
    try:
        return run(args) if args.cmd == "run" else table(args)
    except SuiteError as e:  # a damaged checkpoint or suite file
        print(f"table4_runs: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
