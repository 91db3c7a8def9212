"""Table 4 at scale, run type by type and resumable across sessions, with its results kept in the repository.

    python benchmarks/table4_runs.py run --out benchmarks/results/physics_oracle --fidelity physics \\
        [--backend oracle] [--vision-dir DIR] [--types pickup_deliver ...] [--per-type 30] [--seed 5000] [--first N]
    python benchmarks/table4_runs.py table --out benchmarks/results/physics_oracle [--out OTHER ...] [--common]
        [--failures] [--classes] [--changed]
    python benchmarks/table4_runs.py rerun --from benchmarks/results/physics_oracle --out benchmarks/results/B \\
        [--targets microwave time_machine ...] [--matching REGEX] [--ids ID ...] [--failed] [--types ...]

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
what ended them (the last failed step, its numbers and instance suffixes blanked), largest first;
``--changed`` lists the missions whose outcome differs from the first OUT's (of a rerun, the ones
it re-ran) and how many of them repeated every step and message.
A type not yet complete is "running" while a ``run`` on this machine is at it (its process is
alive; ``suites/<type>.running`` says which), else "stopped".

``rerun`` measures a change without running the whole suite again: it runs, at this checkout's code,
only the missions of a finished run (``--from``, its complete types) with a step on one of
``--targets`` (or on an object its scene puts on or in one), a step message ``--matching`` finds, an
id of ``--ids``, or (``--failed``) that failed, into ``--out``, whose ``rerun.json`` says which (a rerun may be re-run from in turn); ``table``
reads that directory as the run with those missions in place of its own. That is the same result as a full run where the change touches only those missions' code paths: a physics
mission that takes the same path runs the same (four missions re-run at a later commit repeated
every step and message of the earlier run, numbers included: docs/BENCHMARKS.md, session 28).
Which targets a change touches is the user's call; one rerun per core, other ``--types``, may share
an ``--out``.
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
from sim.files import atomic_write_text  # noqa: E402
from sim.skills import OK  # noqa: E402

PAPER_TABLE4 = ROOT / "conf" / "reference" / "paper_table4.yaml"


def finished(out: Path, mtype: str) -> tuple[list[dict[str, Any]], bool]:
    """The missions of ``mtype`` that have run under ``out``, and whether the type is complete.

    For a ``rerun`` directory: the run it re-runs, each re-run mission in place of that run's (the
    rest as they ran there); complete when that run's type is, the rerun has chosen from it, and
    every chosen mission has re-run."""
    base = _rerun_of(out)
    if base is not None:
        rows, complete = finished(base, mtype)
        again = {r["id"]: r for r in _own(out, mtype)[0]}
        picked = json.loads((out / "rerun.json").read_text())["chosen"]
        # a type the rerun has not chosen from yet (it was not complete in the run then) is not done
        done = mtype in picked and set(picked[mtype]) <= set(again)
        return [again.get(r["id"], r) for r in rows], complete and done
    return _own(out, mtype)


def _own(out: Path, mtype: str) -> tuple[list[dict[str, Any]], bool]:
    """The missions of ``mtype`` run into ``out`` itself, and whether its suite there is complete."""
    done = out / mtype / "missions.jsonl"
    if done.is_file():
        return [json.loads(x) for x in done.read_text().splitlines() if x.strip()], True
    part = Checkpoint(out / mtype, {}).path
    return (Checkpoint.read(part)[1] if part.is_file() else []), False


def source_of(out: Path, mtype: str) -> dict[str, Path]:
    """Mission id -> the directory whose own result for it ``finished(out, mtype)`` reads: ``out`` for
    the missions it ran itself, else the run it re-runs missions of, that one's, and so on."""
    own = {r["id"]: out for r in _own(out, mtype)[0]}
    base = _rerun_of(out)
    return {**(source_of(base, mtype) if base is not None else {}), **own}


def _rerun_of(out: Path) -> Path | None:
    """The results directory that ``out`` re-runs missions of (its rerun.json), or None."""
    f = out / "rerun.json"
    return (out / json.loads(f.read_text())["from"]).resolve() if f.is_file() else None


def _lineage(out: Path) -> list[Path]:
    """``out``, the run it re-runs missions of, that one's, ... up to a run that re-runs none."""
    chain = [out]
    while (up := _rerun_of(chain[-1])) is not None:
        chain.append(up)
    return chain


def touches(
    mission: dict[str, Any], scene: dict[str, Any], targets: set[str], matching: re.Pattern[str] | None = None
) -> bool:
    """Whether a mission's transcript has a step on one of ``targets`` (fixtures, objects, ``lamp``), or
    on an object that its scene puts on or in one of them (taken from an open microwave, the mission
    never names the microwave), or (``matching``) a step whose message that pattern finds."""
    inside = {o["id"] for o in scene.get("objects", []) if o.get("on") in targets or o.get("under") in targets}
    return any(
        s.get("target") in targets
        or s.get("target") in inside
        or (matching is not None and matching.search(s.get("message", "")) is not None)
        for turn in mission.get("transcript", [])
        for s in turn.get("steps", [])
    )


def _steps(mission: dict[str, Any]) -> list[tuple[Any, ...]]:
    """A mission's steps as (action, target, status, message), in order."""
    return [
        (s.get("action"), s.get("target"), s.get("status"), s.get("message"))
        for turn in mission.get("transcript", [])
        for s in turn.get("steps", [])
    ]


def _chosen_by(spec: dict[str, Any]) -> str:
    """What a rerun.json chose its missions by, in words."""
    parts = [f"touching {', '.join(spec['targets'])}"] if spec.get("targets") else []
    parts += [f"with a step message matching {spec['matching']!r}"] if spec.get("matching") else []
    parts += ["that failed"] if spec.get("failed") else []
    parts += [f"named ({len(spec['ids'])})"] if spec.get("ids") else []
    return "those " + " or ".join(parts)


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
    out = Path(args.out)
    if _rerun_of(out) is not None:
        print(f"table4_runs: error: {out} is a rerun; go on with it with `table4_runs.py rerun`", file=sys.stderr)
        return 2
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
    if args.backend == "maskrcnn" and not args.vision_dir:
        args.vision_dir = str(ROOT / "artifacts" / "runtime_vision")  # beast missions' default, named
    if args.vision_dir and not (Path(args.vision_dir) / "model.safetensors").is_file():
        print(
            f"table4_runs: error: no maskrcnn weights (model.safetensors) in {args.vision_dir}; "
            "train them with `beast-train-vision` or pass --vision-dir",
            file=sys.stderr,
        )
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
        stop = args.first - len(rows) if args.first else None
        what = f"up to {args.first}" if args.first else "the rest"
        print(f"table4_runs: {t}: {len(rows)} of {n} missions done, running {what}", file=sys.stderr)
        code = _run_type(out, t, sdir / f"{t}.jsonl", sha, len(rows), n, bundle, args, stop)
        if code:
            return code
    return 0


def _run_type(
    out: Path,
    t: str,
    suite: Path,
    sha: str,
    before: int,
    n: int,
    bundle: Path,
    args: argparse.Namespace,
    stop: int | None = None,
) -> int:
    """Run (or go on with) the missions of ``suite`` into ``out/t`` (``beast missions --resume``),
    logged in runs.jsonl under the full suite's ``sha``; ``stop``: at most this many more."""
    from runtime.cli import main as beast

    log = {
        "type": t,
        "started": datetime.datetime.now().isoformat(timespec="seconds"),
        "missions_before": before,
        "of": n,
        "commit": _git("rev-parse", "--short", "HEAD"),
        # the code, not the results: a run's own checkpoints are tracked files that change under it
        "dirty": bool(_git("status", "--porcelain", "--untracked-files=no", "--", ".", ":(exclude)benchmarks/results")),
        "bundle": bundle_id(bundle),
        "suite_sha256": sha,
    }
    if args.vision_dir:
        from train.vision.training import weights_id

        log["vision"] = weights_id(args.vision_dir)
    with (out / "runs.jsonl").open("a") as fh:
        fh.write(json.dumps(log) + "\n")
    argv = ["missions", "--file", str(suite), "--out", str(out / t), "--resume"]
    argv += ["--backend", args.backend, "--fidelity", args.fidelity, "--bundle", str(bundle)]
    if args.vision_dir:
        argv += ["--vision-dir", args.vision_dir]
    if stop:
        argv += ["--stop-after", str(stop)]
    mark = suite.parent / f"{t}.running"  # in the git-ignored suites folder: `table` tells running from stopped
    mark.write_text(json.dumps({"pid": os.getpid(), "host": socket.gethostname()}))
    try:
        beast(argv)
    except SystemExit as e:  # the CLI exits; 0 is a finished type, anything else stops the run
        if e.code not in (0, None):
            return int(e.code) if isinstance(e.code, int) else 2
    finally:
        mark.unlink(missing_ok=True)
    return 0


def rerun(args: argparse.Namespace) -> int:
    """Run again, at this checkout's code, the missions of a finished run that touch ``--targets`` or
    have a step message ``--matching`` finds (or are named by ``--ids``, or failed), into ``--out`` (which ``table`` reads as that run with
    these missions in place of its own)."""
    base, out, bundle = Path(args.from_dir), Path(args.out), Path(args.bundle)

    def fail(msg: str) -> int:
        print(f"table4_runs: error: {msg}", file=sys.stderr)
        return 2

    if not (base / "run.json").is_file():
        return fail(f"{base} holds no run (no run.json); `table4_runs.py run --out {base}` makes one")
    if not args.targets and not args.matching and not args.ids and not args.failed:
        return fail("say which missions to re-run: --targets, --matching, --ids, --failed (any of them)")
    if not bundle.is_dir():
        return fail(f"no runtime bundle at {bundle}; run `beast-pipeline` (make demo) first")
    types = args.types or list(MISSION_TYPES)
    bad = [t for t in types if t not in MISSION_TYPES]
    if bad:
        return fail(f"unknown mission type {bad[0]!r}; choose from {', '.join(MISSION_TYPES)}")
    ran = {t: finished(base, t) for t in MISSION_TYPES}  # (rows, complete): read once, each is a whole file
    partial = [t for t in types if not ran[t][1]]
    if partial:
        return fail(f"{base}'s {partial[0]} is not complete; finish it first, or leave it out with --types")
    settings = json.loads((base / "run.json").read_text())
    vision = Path(args.vision_dir).name if args.vision_dir else None
    if vision != settings.get("vision"):
        return fail(f"{base} ran with vision weights {settings.get('vision')!r}; pass --vision-dir for those")
    how = argparse.Namespace(backend=settings["backend"], fidelity=settings["fidelity"], vision_dir=args.vision_dir)
    try:
        matching = re.compile(args.matching) if args.matching else None
    except re.error as e:
        return fail(f"--matching {args.matching!r} is not a regular expression ({e})")
    spec = {
        "from": os.path.relpath(base.resolve(), out.resolve()),
        "targets": sorted(set(args.targets or [])),
        "matching": args.matching,
        # null when not given: a rerun.json written before these options (without them) compares equal
        "ids": sorted(set(args.ids)) if args.ids else None,
        "failed": True if args.failed else None,
    }

    have = json.loads((out / "rerun.json").read_text()) if (out / "rerun.json").is_file() else None
    if have is not None and {k: have.get(k) for k in spec} != spec:
        return fail(f"{out} re-runs {have.get('from')} for {have.get('targets')}; use another --out")
    if have is None and out.exists() and any(out.iterdir()):
        return fail(f"{out} is not empty and not a rerun; use another --out")
    root = _lineage(base)[-1]  # the run the chain of reruns starts from: its suite (a rerun's is a subset)
    sdir = suites(root, settings["per_type"], settings["seed"])
    # chosen over every complete type, whatever --types says: two reruns into one --out (one per
    # core, other types) write the same rerun.json
    named = set(args.ids or [])
    known = {r["id"] for rows, complete in ran.values() if complete for r in rows}
    if named - known:
        return fail(f"--ids {sorted(named - known)[0]}: no such mission in {base}'s complete types")
    chosen: dict[str, list[str]] = {}
    picked: dict[str, list[str]] = {}  # the suite's own lines, as written
    shas: dict[str, str] = {}
    for t in [t for t in MISSION_TYPES if ran[t][1]]:
        data = (sdir / f"{t}.jsonl").read_bytes()
        shas[t] = hashlib.sha256(data).hexdigest()
        if {r.get("suite_sha256") for r in _runs(root) if r["type"] == t} - {None} - {shas[t]}:
            return fail(
                f"the {t} suite generated now is not the one {root} ran (the scene or mission sampler "
                "changed since): the same ids are other missions, so there is nothing to re-run"
            )
        missions = [(x, json.loads(x)) for x in data.decode().splitlines() if x.strip()]
        scene = {m["id"]: m["scene"] for _, m in missions}
        ids = {
            r["id"]
            for r in ran[t][0]
            if r["id"] in named
            or (args.failed and not r.get("success"))
            or touches(r, scene[r["id"]], set(spec["targets"]), matching)
        }
        picked[t] = [x for x, m in missions if m["id"] in ids]
        chosen[t] = [m["id"] for _, m in missions if m["id"] in ids]
    (out / "suites").mkdir(parents=True, exist_ok=True)
    (out / "suites" / ".gitignore").write_text("*\n")
    atomic_write_text(out / "run.json", json.dumps(settings, indent=1) + "\n")
    atomic_write_text(out / "rerun.json", json.dumps({**spec, "chosen": chosen}, indent=1) + "\n")
    print(
        f"table4_runs: re-running {sum(len(picked[t]) for t in types)} missions of {base} ({_chosen_by(spec)}): "
        + ", ".join(f"{t} {len(picked[t])}" for t in types),
        file=sys.stderr,
    )
    for t in types:
        if not picked[t]:
            continue
        sub = out / "suites" / f"{t}.jsonl"
        atomic_write_text(sub, "".join(x + "\n" for x in picked[t]))
        rows, complete = _own(out, t)
        if complete:
            print(f"table4_runs: {t}: its {len(rows)} re-runs are done; skipped", file=sys.stderr)
            continue
        print(f"table4_runs: {t}: {len(rows)} of {len(picked[t])} re-run", file=sys.stderr)
        code = _run_type(out, t, sub, shas[t], len(rows), len(picked[t]), bundle, how)
        if code:
            return code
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
            base = _rerun_of(o)
            ancestors = _lineage(o)[1:]  # the runs this one re-runs missions of, and theirs
            for label, dirs in ([("the rest ran at", ancestors)] if base else []) + [
                ("re-ran at" if base else "ran at", [o])
            ]:
                runs = [r for d in dirs for r in _runs(d)]
                commits = sorted(
                    {
                        f"{r['commit']}{'+dirty' if r['dirty'] else ''} (bundle {r['bundle']}"
                        + (f", vision {r['vision']})" if r.get("vision") else ")")
                        for r in runs
                    }
                )
                if commits:
                    print(f"  {label}: {', '.join(commits)}")
            if base:
                spec = json.loads((o / "rerun.json").read_text())
                print(
                    f"  re-runs {sum(len(v) for v in spec['chosen'].values())} missions of {base.name} "
                    f"({_chosen_by(spec)}); the rest as they ran there"
                )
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
    if args.sources:
        for o in outs:
            print(f"\n## {o.name}: where its missions ran\n")
            print("| directory | commits (runs.jsonl) | missions | succeeded |")
            print("|---|---|---|---|")
            by: dict[Path, list[bool]] = {}
            for t in MISSION_TYPES:
                src = source_of(o, t)
                for r in finished(o, t)[0]:
                    by.setdefault(src[r["id"]], []).append(bool(r["success"]))
            for d in _lineage(o):
                if d in by:
                    commits = ", ".join(sorted({r["commit"] for r in _runs(d)})) or "-"
                    print(f"| {d.name} | {commits} | {len(by[d])} | {sum(by[d])} |")
    if args.changed and len(outs) > 1:
        for o in outs[1:]:
            print(f"\n## {outs[0].name} -> {o.name}: missions whose outcome changed\n")
            same = differ = 0
            for t in MISSION_TYPES:
                before = {r["id"]: r for r in finished(outs[0], t)[0]}
                # of a rerun, the missions it re-ran (the rest are the run's own)
                for r in (_own if _rerun_of(o) is not None else finished)(o, t)[0]:
                    b = before.get(r["id"])
                    if b is None:
                        continue
                    if _steps(b) == _steps(r):
                        same += 1
                    else:
                        differ += 1
                    if b["success"] != r["success"]:
                        print(
                            f"- {r['id']}: {'succeeded' if b['success'] else 'failed'} -> {'succeeded' if r['success'] else 'failed'}"
                        )
            print(f"\n{same + differ} missions compared: {same} with the same steps and messages, {differ} not")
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
    e = sub.add_parser("rerun", help="run again the missions of a finished run that touch some fixtures or objects")
    e.add_argument("--from", dest="from_dir", required=True, help="the results directory of the run to re-run from")
    e.add_argument("--out", required=True, help="results directory for the re-runs (commit it to keep them)")
    e.add_argument("--targets", nargs="+", help="fixtures / objects: missions with a step on one are re-run")
    e.add_argument("--matching", help="a regular expression: missions with a step message it finds are re-run too")
    e.add_argument("--ids", nargs="+", help="missions by id (pickup_deliver-017 ...): re-run too")
    e.add_argument("--failed", action="store_true", help="the run's failed missions are re-run too")
    e.add_argument("--types", nargs="+", help="mission types, in this order (default: all)")
    e.add_argument("--bundle", default=str(ROOT / "artifacts" / "runtime"), help="runtime bundle")
    e.add_argument("--vision-dir", help="maskrcnn weights (those the run re-run from used)")
    t = sub.add_parser("table", help="print what has run so far")
    t.add_argument("--out", nargs="+", required=True, help="results directories, one column each")
    t.add_argument("--failures", action="store_true", help="also list each failed mission's failed steps")
    t.add_argument("--classes", action="store_true", help="also group the failed missions by what ended them")
    t.add_argument("--common", action="store_true", help="count only the missions every --out has run")
    t.add_argument(
        "--sources", action="store_true", help="also count, per directory of a rerun chain, the missions taken from it"
    )
    t.add_argument(
        "--changed", action="store_true", help="also list the missions whose outcome differs from the first --out's"
    )
    args = ap.parse_args(argv)
    try:
        return {"run": run, "rerun": rerun, "table": table}[args.cmd](args)
    except SuiteError as e:  # a damaged checkpoint or suite file
        print(f"table4_runs: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
