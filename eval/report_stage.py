"""``beast-report``: run the evaluation stages at a configured scale and write one report (Hydra stage).

    beast-report                                         default scale (conf/report_scale/default.yaml)
    beast-report report_scale=ci gate=true               CI scale; exit 1 with a table of what regressed
    beast-report report_scale=ci update_reference=true   rewrite eval/reference/ci.json from this run
    beast-report report_scale=ci update_reference=true reference_from=artifacts/reports/ci_X
                                                         ... from a finished report's metrics.json (no rerun)
    beast-report stages=[qualitative,performance] inputs.bundle_dir=artifacts/runtime \\
        inputs.data_dir=artifacts/data 'inputs.eval_dir=artifacts/reports/predictor/*'

Each stage runs as its own process, like ``beast-pipeline`` (the existing ``beast-*`` stages, the
``beast`` command and the benchmark scripts), with its output under ``work_dir`` and its log in
``work_dir/logs/``. An output given under ``inputs`` is used instead of running that step. The
report (``out/report.md``, ``report.html`` with the figures inline, flat ``metrics.json`` and the
PNGs) is written in one atomic step; a section whose stage did not run or failed says which
command makes it. ``gate=true`` compares the metrics with the reference (eval/regression_gate.py).
"""

from __future__ import annotations

import datetime as _dt
import glob
import json
import os
import platform
import shlex
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml
from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf

from eval.regression_gate import Tolerances, compare, load_reference, ontology_hash, write_reference
from eval.report_sections import (
    Section,
    exploration_section,
    missions_section,
    performance_section,
    qualitative_section,
    table1_section,
    vision_section,
)
from sim.files import atomic_directory, atomic_write_json, atomic_write_text
from sim.stage import CONF_DIR, Paths, StageError, run_stage

PROG = "beast-report"
ROOT = CONF_DIR.parent
STAGES = ("predictor", "qualitative", "vision", "missions", "exploration", "performance")
BACKENDS = ("oracle", "maskrcnn")
METHODS = ("commonsense", "naive")
# module run by ``python -m`` -> the console script a person types (for the commands the report names)
CONSOLE = {
    "augment.cli": "beast-augment",
    "train.cli": "beast-train",
    "eval.cli": "beast-eval",
    "train.vision.render_cli": "beast-render-vision",
    "train.vision.cli": "beast-train-vision",
    "eval.vision_cli": "beast-eval-vision",
    "runtime.cli": "beast",
}


# -- configuration (conf/report.yaml, conf/report_scale/*.yaml) ------------------------------------------
@dataclass
class PredictorScale:
    augment: list[str] = field(default_factory=list)
    train: list[str] = field(default_factory=list)
    train_examples: int = 0
    eval_examples_per_split: int = 0
    nn_train_examples: int = 0


@dataclass
class VisionScale:
    scenes: int = 120
    image_size: int = 128
    train_steps: int = 400
    batch_size: int = 4
    max_minutes: float = 40.0
    eval_frames: int = 0
    # a packaged detector (beast-train-vision runtime_dir), relative to the repository root: evaluated and
    # used by the missions instead of one trained at this scale; its scenes then all go to the test split
    weights: str = ""
    first_seed: int = -1  # first rendered scene; -1: the report's seed


@dataclass
class MissionsScale:
    per_type: int = 30
    backends: list[str] = field(default_factory=lambda: list(BACKENDS))
    fidelity: str = "fast"
    limit: int = 0
    # backend -> run only the first K missions of each type with it (beast missions --first-per-type)
    first_per_type: dict[str, int] = field(default_factory=dict)


@dataclass
class ExplorationScale:
    scenes_per_suite: int = 10
    first_seed: int = 8000
    suites: list[str] = field(default_factory=list)
    methods: list[str] = field(default_factory=lambda: list(METHODS))
    acsg_seed: int = 3


@dataclass
class PerformanceScale:
    parse_n: int = 300
    train_steps: int = 30


@dataclass
class ReportScale:
    name: str = MISSING
    seed: int = 0
    threads: int = 2
    predictor: PredictorScale = field(default_factory=PredictorScale)
    vision: VisionScale = field(default_factory=VisionScale)
    missions: MissionsScale = field(default_factory=MissionsScale)
    exploration: ExplorationScale = field(default_factory=ExplorationScale)
    performance: PerformanceScale = field(default_factory=PerformanceScale)


@dataclass
class ReportInputs:
    data_dir: str = ""
    bundle_dir: str = ""
    eval_dir: str = ""
    vision_data_dir: str = ""
    vision_checkpoint_dir: str = ""
    vision_eval_maskrcnn: str = ""
    vision_eval_oracle: str = ""
    missions_oracle: str = ""
    missions_maskrcnn: str = ""
    exploration_json: str = ""
    acsg_png: str = ""
    performance_json: str = ""


@dataclass
class ReportConfig:
    stamp: str = MISSING
    out: str = MISSING
    work_dir: str = MISSING
    stages: list[str] = field(default_factory=lambda: list(STAGES))
    inputs: ReportInputs = field(default_factory=ReportInputs)
    gate: bool = False
    update_reference: bool = False
    reference_from: str = ""  # with update_reference: take the metrics of this finished report instead of a run
    reference_file: str = MISSING
    tolerances: str = MISSING
    qualitative: str = MISSING
    paper_table4: str = MISSING
    explore_config: str = MISSING
    print_summary: bool = True
    scale: ReportScale = field(default_factory=ReportScale)
    paths: Paths = field(default_factory=Paths)


ConfigStore.instance().store(name="report_schema", node=ReportConfig)


def vision_weights(v: Any) -> Path:
    """``scale.vision.weights`` as a path (relative ones from the repository root)."""
    w = Path(v.weights)
    return w if w.is_absolute() else ROOT / w


def load_instructions(path: str | Path) -> list[dict[str, Any]]:
    """conf/report/instructions.yaml, every expected label checked against the ontology."""
    from sim.ontology import default_ontology

    path = Path(path)
    if not path.is_file():
        raise StageError(f"qualitative={path} does not exist")
    rows = (yaml.safe_load(path.read_text()) or {}).get("instructions")
    if not isinstance(rows, list) or not rows:
        raise StageError(f"{path}: needs a non-empty list `instructions` of {{kind, text, expected}}")
    onto = default_ontology()
    for i, r in enumerate(rows):
        if not isinstance(r, dict) or not isinstance(r.get("text"), str) or not isinstance(r.get("expected"), list):
            raise StageError(
                f"{path}: instructions[{i}] needs `text` (a string) and `expected` ([[action, object], ...])"
            )
        problem = onto.validate_sequence(r["expected"])
        if problem is not None:
            raise StageError(f"{path}: instructions[{i}] ({r['text']!r}): {problem}")
        r.setdefault("kind", "")
    return rows


def validate(cfg: DictConfig) -> None:
    unknown = [s for s in cfg.stages if s not in STAGES]
    if unknown:
        raise StageError(f"stages names unknown stages {unknown}; use some of {list(STAGES)}")
    if cfg.gate and cfg.update_reference:
        raise StageError("gate=true and update_reference=true together: gate a run, or rewrite the reference")
    if cfg.reference_from:
        if not cfg.update_reference:
            raise StageError("reference_from= is for update_reference=true (adopt a finished report's metrics)")
        if not (Path(cfg.reference_from) / "metrics.json").is_file():
            raise StageError(f"reference_from={cfg.reference_from} has no metrics.json; give a beast-report out dir")
    for key in ("out", "work_dir"):
        if Path(cfg[key]).is_file():
            raise StageError(f"{key}={cfg[key]} is a file; give a directory path")
    s = cfg.scale
    if s.threads < 0:
        raise StageError(f"scale.threads={s.threads}: must be zero (torch's default) or positive")
    for key in ("train_examples", "eval_examples_per_split", "nn_train_examples"):
        if s.predictor[key] < 0:
            raise StageError(f"scale.predictor.{key}={s.predictor[key]}: must be zero (all) or positive")
    for key in ("scenes", "train_steps", "batch_size"):
        if s.vision[key] < 1:
            raise StageError(f"scale.vision.{key}={s.vision[key]}: must be at least 1")
    if not 16 <= s.vision.image_size <= 1024:
        raise StageError(f"scale.vision.image_size={s.vision.image_size}: use 16..1024 pixels")
    if s.vision.eval_frames < 0 or s.vision.max_minutes <= 0:
        raise StageError("scale.vision.eval_frames must be >= 0 and scale.vision.max_minutes > 0")
    if s.vision.weights:
        w = vision_weights(s.vision)
        if not ((w / "model.safetensors").is_file() and (w / "config.json").is_file()):
            raise StageError(
                f"scale.vision.weights={s.vision.weights}: no model.safetensors and config.json there; give a "
                "beast-train-vision runtime_dir (e.g. benchmarks/weights/maskrcnn_4000) or weights= to train one"
            )
    if s.missions.per_type < 1 or s.missions.limit < 0:
        raise StageError(f"scale.missions.per_type={s.missions.per_type}: must be at least 1 (limit >= 0)")
    wrong = {b: k for b, k in s.missions.first_per_type.items() if b not in BACKENDS or k < 0}
    if wrong:
        raise StageError(
            f"scale.missions.first_per_type={wrong}: keys must be backends {list(BACKENDS)}, values at least 0"
        )
    bad = [b for b in s.missions.backends if b not in BACKENDS]
    if bad:
        raise StageError(f"scale.missions.backends names unknown backends {bad}; use some of {list(BACKENDS)}")
    if s.missions.fidelity not in ("fast", "physics"):
        raise StageError(f"scale.missions.fidelity={s.missions.fidelity}: use fast or physics")
    if s.exploration.scenes_per_suite < 1:
        raise StageError(f"scale.exploration.scenes_per_suite={s.exploration.scenes_per_suite}: must be at least 1")
    known = (yaml.safe_load(Path(cfg.explore_config).read_text()) or {}).get("suites", {}).get("names", [])
    bad = [x for x in s.exploration.suites if x not in known]
    if bad:
        raise StageError(f"scale.exploration.suites names unknown suites {bad}; use some of {known}")
    bad = [x for x in s.exploration.methods if x not in METHODS]
    if bad:
        raise StageError(f"scale.exploration.methods names unknown methods {bad}; use some of {list(METHODS)}")
    if s.performance.parse_n < 1 or s.performance.train_steps < 0:
        raise StageError("scale.performance.parse_n must be >= 1 and scale.performance.train_steps >= 0")
    Tolerances.load(cfg.tolerances)
    load_instructions(cfg.qualitative)
    if cfg.gate:
        load_reference(cfg.reference_file, str(s.name))  # a foreign or missing reference fails before any work


# -- running the stages -------------------------------------------------------------------------------------
def resolve_input(value: str) -> Path | None:
    """An ``inputs.*`` value: empty -> None; a glob -> its newest match (None when nothing matches)."""
    if not value:
        return None
    if any(ch in value for ch in "*?["):
        matches = [Path(p) for p in glob.glob(value)]
        return max(matches, key=lambda p: p.stat().st_mtime) if matches else None
    return Path(value)


def display(cmd: list[str]) -> str:
    """A subprocess command as a person would type it (console script names, not ``python -m``)."""
    if len(cmd) > 2 and cmd[1] == "-m":
        return shlex.join([CONSOLE.get(cmd[2], f"python -m {cmd[2]}"), *cmd[3:]])
    if len(cmd) > 1 and cmd[1].endswith(".py"):
        return shlex.join(["python", os.path.relpath(cmd[1], ROOT), *cmd[2:]])
    return shlex.join(cmd)


class StageRunner:
    """Runs each step as a subprocess with its log in ``work/logs``; remembers wall time and status."""

    def __init__(self, work: Path, threads: int) -> None:
        self.work = work
        self.logs = work / "logs"
        self.logs.mkdir(parents=True, exist_ok=True)
        self.seconds: dict[str, float] = {}
        self.failed: dict[str, str] = {}  # step -> one line: what failed and where its log is
        self.env = {**os.environ}
        for key, value in {
            "MUJOCO_GL": "egl",
            "PYOPENGL_PLATFORM": "egl",
            "HF_HUB_OFFLINE": "1",
            "TRANSFORMERS_OFFLINE": "1",
            "HF_DATASETS_OFFLINE": "1",
            "TOKENIZERS_PARALLELISM": "false",
        }.items():
            self.env.setdefault(key, value)
        if threads:
            self.env.setdefault("OMP_NUM_THREADS", str(threads))

    def run(self, step: str, cmd: list[str], stdout: Path | None = None) -> bool:
        log = self.logs / f"{step}.log"
        print(f"== {PROG}: {step}: {display(cmd)}", flush=True)
        t0 = time.perf_counter()
        with open(log, "w") as err, open(stdout, "w") if stdout else open(os.devnull, "w") as out:
            rc = subprocess.call(cmd, stdout=out if stdout else err, stderr=err, env=self.env)
        self.seconds[step] = round(time.perf_counter() - t0, 1)
        if rc == 0:
            print(f"   {step}: ok in {self.seconds[step]:.0f} s", flush=True)
            return True
        tail = [ln for ln in log.read_text(errors="replace").splitlines() if ln.strip()][-3:]
        self.failed[step] = f"{display(cmd)}  # failed (exit {rc}); log {log}" + (
            f": {tail[-1].strip()[:300]}" if tail else ""
        )
        print(f"   {step}: FAILED (exit {rc}) in {self.seconds[step]:.0f} s; log {log}", flush=True)
        for ln in tail:
            print(f"   | {ln[:300]}", flush=True)
        return False

    def available(self, cmd: list[str]) -> bool:
        """Whether a command exists here (``--help`` exits 0): for stages other people are still building."""
        try:
            return subprocess.run(cmd, env=self.env, capture_output=True, timeout=300).returncode == 0
        except (OSError, subprocess.TimeoutExpired):
            return False

    def how(self, step: str, default: str) -> str:
        """The command a missing section names: the failed one with its log, or how to make it."""
        return self.failed.get(step, default)


@dataclass
class StageOutputs:
    """Where each stage's output is (None: not made and not given)."""

    data_dir: Path | None = None
    bundle_dir: Path | None = None
    eval_dir: Path | None = None
    qualitative: list[dict[str, Any]] | None = None
    vision_data_dir: Path | None = None
    vision_checkpoint_dir: Path | None = None
    vision_eval: dict[str, Path | None] = field(default_factory=dict)
    missions: dict[str, Path | None] = field(default_factory=dict)
    missions_note: str = ""
    exploration_json: Path | None = None
    acsg_png: Path | None = None
    performance_json: Path | None = None


def _ok(path: Path, marker: str) -> Path | None:
    return path if (path / marker).is_file() else None


def run_stages(cfg: DictConfig, runner: StageRunner) -> StageOutputs:
    s, inp, work, py = cfg.scale, cfg.inputs, runner.work, sys.executable
    threads, seed, stages = int(s.threads), int(s.seed), set(cfg.stages)
    out = StageOutputs(
        data_dir=resolve_input(inp.data_dir),
        bundle_dir=resolve_input(inp.bundle_dir),
        eval_dir=resolve_input(inp.eval_dir),
        vision_data_dir=resolve_input(inp.vision_data_dir),
        vision_checkpoint_dir=resolve_input(inp.vision_checkpoint_dir),
        vision_eval={
            "maskrcnn": resolve_input(inp.vision_eval_maskrcnn),
            "oracle": resolve_input(inp.vision_eval_oracle),
        },
        missions={b: resolve_input(inp[f"missions_{b}"]) for b in s.missions.backends},
        exploration_json=resolve_input(inp.exploration_json),
        acsg_png=resolve_input(inp.acsg_png),
        performance_json=resolve_input(inp.performance_json),
    )
    cache = work / "cache" / "encoder"

    if "predictor" in stages:
        if out.data_dir is None:
            d = work / "data"
            cmd = [py, "-m", "augment.cli", f"out_dir={d}", f"seed={seed}", "progress=false", *s.predictor.augment]
            out.data_dir = d if runner.run("predictor.augment", cmd) else None
        if out.bundle_dir is None and out.data_dir is not None:
            r = work / "runtime"
            cmd = [
                py, "-m", "train.cli", f"data_dir={out.data_dir}", f"out_dir={work / 'predictor'}",
                f"runtime_dir={r}", f"cache_dir={cache}", f"seed={seed}", "progress=false",
                f"trainer.num_threads={threads}", f"trainer.max_train_examples={s.predictor.train_examples}",
                *s.predictor.train,
            ]  # fmt: skip
            out.bundle_dir = r if runner.run("predictor.train", cmd) else None
        if out.eval_dir is None and out.bundle_dir is not None and out.data_dir is not None:
            e = work / "eval"
            cmd = [
                py, "-m", "eval.cli", f"bundle_dir={out.bundle_dir}", f"data_dir={out.data_dir}", f"out={e}",
                f"max_examples={s.predictor.eval_examples_per_split}", f"seed={seed}",
                f"nn_train_examples={s.predictor.nn_train_examples}", f"cache_dir={cache}", "progress=false",
            ]  # fmt: skip
            out.eval_dir = e if runner.run("predictor.eval", cmd) else None

    if "qualitative" in stages and out.bundle_dir is not None:
        rows = load_instructions(cfg.qualitative)
        src, dst = work / "qualitative_in.jsonl", work / "qualitative_out.jsonl"
        atomic_write_text(src, "".join(json.dumps({"instruction": r["text"]}) + "\n" for r in rows))
        cmd = [py, "-m", "runtime.cli", "parse", "--file", str(src), "--bundle", str(out.bundle_dir)]
        if runner.run("qualitative", [*cmd, "--threads", str(threads)] if threads else cmd, stdout=dst):
            parsed = [json.loads(ln) for ln in dst.read_text().splitlines() if ln.strip()]
            out.qualitative = [{**r, **p} for r, p in zip(rows, parsed, strict=False)]

    if "vision" in stages:
        v = s.vision
        if v.weights and out.vision_checkpoint_dir is None:
            out.vision_checkpoint_dir = vision_weights(v)  # evaluated as it is, not trained here
        if out.vision_data_dir is None:
            d = work / "vision_data"
            cmd = [
                py, "-m", "train.vision.render_cli", f"out_dir={d}", f"data.n_scenes={v.scenes}",
                f"data.first_seed={seed if v.first_seed < 0 else v.first_seed}", f"data.image_size={v.image_size}",
                "progress=false",
            ]  # fmt: skip
            if v.weights:  # nothing to train: every rendered scene is a test scene
                cmd.append("data.fractions={train:0.0,val:0.0,test:1.0}")
            out.vision_data_dir = d if runner.run("vision.render", cmd) else None
        if out.vision_checkpoint_dir is None and out.vision_data_dir is not None:
            c = work / "vision"
            cmd = [
                py, "-m", "train.vision.cli", f"data_dir={out.vision_data_dir}", f"out_dir={c}",
                f"state_dir={work / 'vision_state'}", f"runtime_dir={work / 'runtime_vision'}", f"seed={seed}",
                "progress=false", f"trainer.steps={v.train_steps}", f"trainer.batch_size={v.batch_size}",
                f"trainer.max_minutes={v.max_minutes}", f"trainer.num_threads={threads}",
            ]  # fmt: skip
            out.vision_checkpoint_dir = c if runner.run("vision.train", cmd) else None
        for b in BACKENDS:
            if out.vision_eval[b] is not None or out.vision_data_dir is None:
                continue
            if b == "maskrcnn" and out.vision_checkpoint_dir is None:
                continue
            e = work / f"vision_eval_{b}"
            cmd = [
                py, "-m", "eval.vision_cli", f"backend={b}", f"data_dir={out.vision_data_dir}", f"out={e}",
                f"max_frames={v.eval_frames}", f"num_threads={threads}",
            ]  # fmt: skip
            if out.vision_checkpoint_dir is not None:
                cmd.append(f"checkpoint_dir={out.vision_checkpoint_dir}")
            out.vision_eval[b] = e if runner.run(f"vision.eval_{b}", cmd) else None

    if "missions" in stages and any(out.missions[b] is None for b in out.missions):
        m = s.missions
        beast = [py, "-m", "runtime.cli", "missions"]
        if not runner.available([*beast, "--help"]):
            out.missions_note = "`beast missions` is not in this checkout yet"
        elif out.bundle_dir is None:
            out.missions_note = "missions need a runtime bundle (the predictor stage or inputs.bundle_dir)"
        else:
            suite = work / "missions" / "suite.jsonl"
            cmd = [*beast, "--make-suite", str(suite), "--per-type", str(m.per_type), "--seed", str(seed)]
            if runner.run("missions.suite", cmd):
                for b in m.backends:
                    if out.missions[b] is not None:
                        continue
                    d = work / "missions" / b
                    cmd = [
                        *beast, "--file", str(suite), "--out", str(d), "--backend", b, "--fidelity", m.fidelity,
                        "--bundle", str(out.bundle_dir),
                    ]  # fmt: skip
                    if b == "maskrcnn":
                        if out.vision_checkpoint_dir is None:
                            continue
                        packaged = work / "runtime_vision"
                        vision_dir = packaged if (packaged / "config.json").is_file() else out.vision_checkpoint_dir
                        cmd += ["--vision-dir", str(vision_dir)]
                    if m.first_per_type.get(b):
                        cmd += ["--first-per-type", str(m.first_per_type[b])]
                    if m.limit:
                        cmd += ["--limit", str(m.limit)]
                    out.missions[b] = d if runner.run(f"missions.{b}", cmd) else None

    if "exploration" in stages:
        x = s.exploration
        if out.exploration_json is None:
            j = work / "exploration.json"
            cmd = [
                py, str(ROOT / "benchmarks" / "bench_explore.py"), "--size", str(x.scenes_per_suite),
                "--seed", str(x.first_seed), "--suites", ",".join(x.suites), "--methods", ",".join(x.methods),
                "--json", str(j), "--quiet",
            ]  # fmt: skip
            out.exploration_json = j if runner.run("exploration.suites", cmd) else None
        if out.acsg_png is None:
            d = work / "explore_scene"
            cmd = [
                py,
                "-m",
                "runtime.cli",
                "explore",
                "--seed",
                str(x.acsg_seed),
                "--out",
                str(d),
                "--no-frames",
                "--quiet",
            ]
            out.acsg_png = d / "acsg.png" if runner.run("exploration.acsg", cmd) else None

    if "performance" in stages and out.performance_json is None and out.bundle_dir and out.data_dir:
        p = s.performance
        raw = work / "performance_stdout.txt"
        cmd = [
            py, str(ROOT / "benchmarks" / "bench_predictor.py"), "--bundle", str(out.bundle_dir),
            "--data", str(out.data_dir), "--n", str(p.parse_n), "--threads", str(threads or os.cpu_count() or 1),
            "--train-steps", str(p.train_steps),
        ]  # fmt: skip
        if runner.run("performance", cmd, stdout=raw):
            lines = raw.read_text().splitlines()
            bench_machine = next((ln.split(":", 1)[1].strip() for ln in lines if ln.startswith("machine:")), "")
            rows = json.loads(next(ln for ln in reversed(lines) if ln.startswith("{")))
            out.performance_json = atomic_write_json(
                work / "performance.json",
                {"command": display(cmd), "machine": bench_machine or machine(), "rows": rows},
            )
    return out


# -- the report ---------------------------------------------------------------------------------------------
def machine() -> str:
    return f"{platform.platform()}, {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs"


def git_commit() -> str:
    try:
        sha = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True, timeout=30)
        dirty = subprocess.run(["git", "status", "--porcelain"], cwd=ROOT, capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired):
        return "unknown"
    if sha.returncode != 0:
        return "unknown"
    return sha.stdout.strip()[:12] + (" (with uncommitted changes)" if dirty.stdout.strip() else "")


def build_sections(cfg: DictConfig, out: StageOutputs, runner: StageRunner, fig_dir: Path) -> list[Section]:
    s = cfg.scale
    sections = [
        table1_section(
            out.eval_dir,
            runner.how(
                "predictor.eval",
                runner.how(
                    "predictor.train",
                    runner.how(
                        "predictor.augment",
                        (
                            f"beast-report stages=[predictor] report_scale={s.name}\n"
                            "# or point at a finished evaluation (beast-eval out=DIR): beast-report inputs.eval_dir=DIR"
                        ),
                    ),
                ),
            ),
        ),  # fmt: skip
        qualitative_section(
            out.qualitative,
            runner.how(
                "qualitative",
                "beast-report stages=[predictor,qualitative]  # or: stages=[qualitative] inputs.bundle_dir=artifacts/runtime",
            ),
            "" if out.bundle_dir or "qualitative" not in cfg.stages else "no runtime bundle to parse with",
        ),
    ]
    vision_how = {
        b: runner.how(
            f"vision.eval_{b}",
            runner.how(
                "vision.train" if b == "maskrcnn" else "vision.render",
                runner.how(
                    "vision.render",
                    f"beast-report stages=[vision] report_scale={s.name}  # or: beast-eval-vision backend={b} "
                    f"out=DIR, then inputs.vision_eval_{b}=DIR",
                ),
            ),
        )
        for b in BACKENDS
    }
    ckpt = out.vision_checkpoint_dir
    sections.append(
        vision_section(
            out.vision_eval,
            vision_how,
            out.vision_data_dir / "summary.json" if out.vision_data_dir else None,
            ckpt / "metrics.json" if ckpt else None,
            s.vision.weights if s.vision.weights and ckpt == vision_weights(s.vision) else "",
        )
    )
    missions_how = {
        b: runner.how(
            f"missions.{b}",
            runner.how(
                "missions.suite",
                (f"# {out.missions_note}\n" if out.missions_note else "")
                + f"beast missions --make-suite suite.jsonl --per-type {s.missions.per_type} --seed {s.seed}\n"
                f"beast missions --file suite.jsonl --out DIR --backend {b} --fidelity {s.missions.fidelity}"
                + (f" --vision-dir {s.vision.weights or 'artifacts/runtime_vision'}" if b == "maskrcnn" else "")
                + (f" --first-per-type {s.missions.first_per_type[b]}" if s.missions.first_per_type.get(b) else "")
                + f"\n# then: beast-report inputs.missions_{b}=DIR  (or stages=[predictor,vision,missions])",
            ),
        )
        for b in s.missions.backends
    }
    paper4 = yaml.safe_load(Path(cfg.paper_table4).read_text()) or {}
    sections.append(missions_section(out.missions, missions_how, paper4, fig_dir / "table4.png"))
    x = s.exploration
    sections.append(
        exploration_section(
            out.exploration_json,
            out.acsg_png,
            runner.how(
                "exploration.suites",
                f"python benchmarks/bench_explore.py --size {x.scenes_per_suite} --seed {x.first_seed} --json F\n"
                "# then: beast-report inputs.exploration_json=F  (or stages=[exploration])",
            ),
            runner.how("exploration.acsg", f"beast explore --seed {x.acsg_seed} --out DIR (DIR/acsg.png)"),
        )
    )
    sections.append(
        performance_section(
            out.performance_json,
            runner.how(
                "performance",
                "python benchmarks/bench_predictor.py --bundle artifacts/runtime --data artifacts/data\n"
                "# or: beast-report stages=[performance] inputs.bundle_dir=artifacts/runtime inputs.data_dir=artifacts/data",
            ),
        )
    )
    return sections


def header_section(cfg: DictConfig, header: dict[str, Any]) -> Section:
    s = cfg.scale
    p, v, m, x = s.predictor, s.vision, s.missions, s.exploration
    every = "all"
    backends = [f"{b}: the first {m.first_per_type[b]} of each" if m.first_per_type.get(b) else b for b in m.backends]
    vision_seed = s.seed if v.first_seed < 0 else v.first_seed
    if v.weights:
        from train.vision.training import weights_id

        digest = weights_id(vision_weights(v))
        detector = f"the committed Mask R-CNN `{v.weights}` (model.safetensors {digest}), evaluated, not trained here"
    else:
        detector = f"Mask R-CNN {v.train_steps} steps at batch {v.batch_size}"
    lines = [
        f"- scale: **{s.name}** (`conf/report_scale/{s.name}.yaml`); stages run: {', '.join(cfg.stages) or 'none'}",
        f"- git commit: `{header['git_commit']}`; ontology hash `{header['ontology_hash'][:12]}`",
        f"- machine: {header['machine']}; Python {platform.python_version()}",
        f"- started {header['started']}; total wall time {header['wall_s']:.0f} s ({header['wall_s'] / 60:.1f} min)",
        f"- seeds: data and training from seed {s.seed}; vision scenes from seed {vision_seed}; missions suite seed "
        f"{s.seed}; exploration "
        f"scenes {x.first_seed}..{x.first_seed + x.scenes_per_suite - 1} per suite, ACSG scene {x.acsg_seed}",
        f"- counts (of the stages this run made): predictor trained on {p.train_examples or every} train examples, {p.eval_examples_per_split or every} "
        f"examples per split evaluated, nearest-neighbour bank {p.nn_train_examples or every}; vision {v.scenes} scenes "
        f"at {v.image_size} px, {detector}; missions {m.per_type} per "
        f"type ({', '.join(backends)}); exploration {x.scenes_per_suite} scenes per suite ({', '.join(x.methods)})",
    ]
    if s.name == "ci" and v.weights:
        lines.append(
            "- CI scale is a regression check: the predictor trains a few minutes on a subset, so its numbers and "
            "the missions' guard the code, not the model (the default scale gives those); the learned vision is a "
            f"real detector (trained once, see {Path(v.weights).parent.as_posix()}/README.md) on scenes it never saw."
        )
    elif s.name == "ci":
        lines.append(
            "- CI scale is a regression check, not a result: the predictor trains a few minutes on a subset, and "
            f"Mask R-CNN trains only {v.train_steps} steps (a few hundred do not fit the CI budget on 2 cores), so the "
            "learned-vision numbers test the code path, not the model; the default scale gives the real numbers."
        )
    lines += ["", "| step | wall time (s) |", "|---|---:|"]
    lines += [f"| {k} | {t:.0f} |" for k, t in header["stage_seconds"].items()] or ["| (no stage ran) | - |"]
    return Section("Run", "\n".join(lines) + "\n")


def adopt_reference(cfg: DictConfig) -> dict[str, float]:
    """``update_reference=true reference_from=DIR``: the reference from a finished report, not a new run."""
    src = Path(cfg.reference_from) / "metrics.json"
    try:
        data = json.loads(src.read_text())
        header, metrics = data["header"], data["metrics"]
    except (json.JSONDecodeError, KeyError, TypeError) as e:
        raise StageError(f"{src} is not a beast-report metrics.json ({e.__class__.__name__}: {e})") from e
    if header.get("scale") != str(cfg.scale.name):
        raise StageError(f"{src} was made at scale {header.get('scale')!r}, not {cfg.scale.name!r}; give report_scale=")
    if header.get("ontology_hash") != ontology_hash():
        raise StageError(f"{src} was made for another ontology version than conf/ontology; rerun the report")
    ref = write_reference(cfg.reference_file, metrics, Tolerances.load(cfg.tolerances), str(cfg.scale.name), header)
    failed = sorted(header.get("failed_steps", {}))
    print(
        f"{PROG}: rewrote {os.path.normpath(cfg.reference_file)} from {src} ({len(ref['metrics'])} gated metrics, "
        f"commit {header.get('git_commit')})" + (f"; warning: steps failed there: {failed}" if failed else "")
    )
    return metrics


def build_report(cfg: DictConfig) -> dict[str, float]:
    if cfg.reference_from:
        return adopt_reference(cfg)
    t0 = time.perf_counter()
    started = _dt.datetime.now().isoformat(timespec="seconds")
    out_dir, work = Path(cfg.out), Path(cfg.work_dir).resolve()
    tol = Tolerances.load(cfg.tolerances)
    runner = StageRunner(work, int(cfg.scale.threads))
    outputs = run_stages(cfg, runner)
    fig_dir = work / "figures"
    sections = build_sections(cfg, outputs, runner, fig_dir)
    metrics: dict[str, float] = {}
    for sec in sections:
        metrics.update(sec.metrics)
    metrics.update({f"timing.{k}_s": v for k, v in runner.seconds.items()})
    header = {
        "scale": str(cfg.scale.name),
        "git_commit": git_commit(),
        "ontology_hash": ontology_hash(),
        "machine": machine(),
        "started": started,
        "stages": list(cfg.stages),
        "seeds": {"seed": int(cfg.scale.seed), "exploration_first_seed": int(cfg.scale.exploration.first_seed)},
        "counts": OmegaConf.to_container(cfg.scale, resolve=True),
        "stage_seconds": dict(runner.seconds),
        "failed_steps": dict(runner.failed),
        "work_dir": str(work),
        "wall_s": round(time.perf_counter() - t0, 1),
    }
    gate_result = None
    if cfg.gate:
        ref = load_reference(cfg.reference_file, str(cfg.scale.name))
        gate_result = compare(ref["metrics"], metrics, tol, os.path.normpath(cfg.reference_file))
        sections.append(Section("Regression gate", gate_result.markdown() + "\n"))
    if cfg.update_reference:
        ref = write_reference(cfg.reference_file, metrics, tol, str(cfg.scale.name), header)
        text = f"Reference rewritten: `{os.path.normpath(cfg.reference_file)}` ({len(ref['metrics'])} gated metrics)."
        if runner.failed:  # recorded in the file too: the metrics of these steps are not guarded until they run
            text += " **Warning:** steps failed, so their metrics are not in it: " + ", ".join(runner.failed) + "."
            print(f"{PROG}: warning: the reference lacks the metrics of the failed steps {list(runner.failed)}")
        sections.append(Section("Regression gate", text + "\n"))
    sections.insert(0, header_section(cfg, header))
    markdown = "# BEAST-EXP evaluation report\n\n" + "\n".join(sec.markdown() for sec in sections)
    from eval.report_html import markdown_to_html

    with atomic_directory(out_dir) as tmp:
        for sec in sections:
            for name, src in sec.figures.items():
                shutil.copyfile(src, tmp / name)
        atomic_write_text(tmp / "report.md", markdown)
        atomic_write_text(tmp / "report.html", markdown_to_html(markdown, tmp))
        atomic_write_json(tmp / "metrics.json", {"header": header, "metrics": metrics})
    print(f"== {PROG}: wrote {out_dir}/report.md, report.html, metrics.json ({header['wall_s']:.0f} s)")
    if cfg.print_summary:
        print("\n".join(sec.markdown() for sec in sections if sec.summary))
    if gate_result is not None and not gate_result.passed:
        if not cfg.print_summary:
            print(gate_result.markdown())
        sys.exit(1)
    return metrics


def main() -> None:
    run_stage(PROG, "report", build_report, validate)


if __name__ == "__main__":
    main()
