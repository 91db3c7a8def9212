"""beast-report: the report from tiny stage outputs, missing sections, the regression gate, bad config."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from conftest import compose_config, run_cli

import eval.cli  # noqa: F401  (registers the eval schema)
import eval.report_stage  # noqa: F401  (registers the report schema)
from eval.regression_gate import Tolerances, compare, ontology_hash
from sim.stage import CONF_DIR, StageError, precheck

SECTIONS = (
    "## Run",
    "## Table 1:",
    "## Table 2:",
    "## Tables 3 and 6:",
    "## Table 4:",
    "## RoboEXP exploration suites",
    "## Performance",
)


def _write(path: Path, obj) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(obj))
    return path


@pytest.fixture(scope="module")
def stage_outputs(tiny_bundle, small_data, tmp_path_factory) -> dict[str, Path]:
    """What each stage writes, made small: a real beast-eval and oracle vision evaluation, the
    documented summary files of missions, exploration and the predictor benchmark, a real ACSG PNG."""
    from eval.cli import evaluate
    from eval.vision_cli import evaluate_backend
    from eval.vision_metrics import confusion_png
    from runtime.explore.acsg import ActionConditionedSceneGraph
    from runtime.grounding import OracleBackend

    root = tmp_path_factory.mktemp("stages")
    cfg = compose_config(
        "eval",
        [
            f"bundle_dir={tiny_bundle}",
            f"data_dir={small_data}",
            f"out={root / 'eval'}",
            f"cache_dir={root / 'cache'}",
            "max_examples=10",
            "baselines=[rule]",
            "progress=false",
        ],
    )
    evaluate(cfg)

    inst = -np.ones((16, 16), int)
    inst[2:8, 2:8], inst[9:14, 9:14] = 0, 1
    frame = SimpleNamespace(
        rgb=np.zeros((16, 16, 3), np.uint8),
        instance=inst,
        instance_ids=["mug_0", "bowl_0"],
        classes={"mug_0": "mug", "bowl_0": "bowl"},
    )
    vis = evaluate_backend(OracleBackend(["mug", "bowl"]), [frame, frame], ["mug", "bowl"], 0.5)
    _write(root / "vision_oracle" / "metrics.json", vis)
    confusion_png(vis["arena"]["confusion"], str(root / "vision_oracle" / "confusion.png"))

    by_type = {"heat": {"n": 2, "success": 1, "rate": 0.5}, "chill": {"n": 2, "success": 2, "rate": 1.0}}
    timing = {"mission_s_mean": 1.5, "parse_ms_mean": 12.0, "ground_ms_mean": 3.0, "execute_ms_mean": 900.0}
    summary = {
        "backend": "oracle",
        "fidelity": "fast",
        "n": 4,
        "success_rate": 0.75,
        "by_type": by_type,
        "timing": timing,
    }
    _write(root / "missions_oracle" / "summary.json", summary)

    s = {
        "n": 2,
        "success": 1.0,
        "object_recovery": 1.0,
        "state_recovery": 1.0,
        "unexplored": 0.0,
        "median_ged": 0.0,
        "actions_per_minimum": 1.0,
        "seconds_per_scene": 4.2,
    }
    _write(root / "exploration.json", {"drawers": {"commonsense": s, "naive": {**s, "success": 0.0}}, "scenes": []})
    g = ActionConditionedSceneGraph()
    g.add_object("table", "table", "fixture")
    g.add_object("mug_0", "mug", "movable")
    g.add_edge("mug_0", "table", "on")
    g.render_png(root / "acsg.png", title="ACSG")

    rows = {"parse latency p50 (ms)": "14.0", "parse latency p95 (ms)": "18.0"}
    _write(root / "performance.json", {"command": "bench", "machine": "test machine", "rows": rows})
    return {
        "bundle": tiny_bundle,
        "data": small_data,
        "eval": root / "eval",
        "vision_oracle": root / "vision_oracle",
        "missions_oracle": root / "missions_oracle",
        "exploration": root / "exploration.json",
        "acsg": root / "acsg.png",
        "performance": root / "performance.json",
    }


def _report_args(o: dict[str, Path], out: Path, *extra: str) -> list[str]:
    return [
        "-m",
        "eval.report_stage",
        "stages=[qualitative]",
        f"inputs.bundle_dir={o['bundle']}",
        f"inputs.data_dir={o['data']}",
        f"inputs.eval_dir={o['eval']}",
        f"inputs.vision_eval_oracle={o['vision_oracle']}",
        f"inputs.missions_oracle={o['missions_oracle']}",
        f"inputs.exploration_json={o['exploration']}",
        f"inputs.acsg_png={o['acsg']}",
        f"inputs.performance_json={o['performance']}",
        f"out={out}",
        f"work_dir={out}_work",
        "report_scale=ci",
        "scale.threads=1",
        *extra,
    ]


@pytest.fixture(scope="module")
def built_report(stage_outputs, tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("report")
    res = run_cli(_report_args(stage_outputs, tmp / "report"), cwd=tmp, env={"BEAST_ARTIFACTS": str(tmp / "art")})
    assert res.returncode == 0, res.stderr[-3000:]
    assert "== beast-report: qualitative: beast parse --file" in res.stdout
    assert "## Table 1:" in res.stdout  # the summary tables end the run's output
    return tmp / "report"


def test_report_from_tiny_stage_outputs_lists_every_section(built_report):
    md = (built_report / "report.md").read_text()
    for title in SECTIONS:
        assert title in md, title
    assert "scale: **ci**" in md and "git commit:" in md and "| qualitative |" in md  # header, wall time per step
    assert "| compound | full sequence |" in md and "rule paired" in md  # Table 1 with the paper and a baseline
    assert "| negation | pick up the mug, not the bowl |" in md
    assert "oracle (ground truth)" in md and "67.29" in md  # Table 3 beside the paper
    assert "| heat | 2 |" in md and "BEAST 22.37%" in md and "34.20%" in md  # Table 4 with the paper's numbers
    assert "### drawers" in md and "![the action-conditioned scene graph" in md
    assert "| parse latency p50 (ms) | 14.0 | test machine |" in md
    # learned vision and its missions were not given: their parts name the command
    assert "beast-eval-vision backend=maskrcnn" in md and "--backend maskrcnn" in md
    # CI scale: the committed detector, for the vision section and the learned missions alike
    assert "--vision-dir benchmarks/weights/maskrcnn_4000" in md and "(oracle, maskrcnn)" in md
    assert "the committed Mask R-CNN `benchmarks/weights/maskrcnn_4000` (model.safetensors 1c69c9f2cad6b294)" in md
    html = (built_report / "report.html").read_text()
    assert html.count('src="data:image/png;base64,') >= 4  # Table 1 (2), confusion, missions bars, ACSG
    for png in ("table1_splits.png", "confusion_oracle.png", "table4.png", "acsg.png"):
        assert (built_report / png).is_file(), png
    m = json.loads((built_report / "metrics.json").read_text())
    assert m["header"]["scale"] == "ci" and "qualitative" in m["header"]["stage_seconds"]
    metrics = m["metrics"]
    for key in (
        "predictor.compound.full_sequence.paired_acc",
        "baselines.rule.compound.paired_acc",
        "qualitative.paired_acc",
        "vision.oracle.arena_mAP",
        "missions.oracle.success_rate",
        "missions.oracle.by_type.heat.rate",
        "exploration.drawers.commonsense.success",
        "performance.parse_latency_p50_ms",
        "timing.qualitative_s",
    ):
        assert isinstance(metrics[key], float), key
    assert metrics["vision.oracle.arena_mAP"] == 1.0 and metrics["missions.oracle.success_rate"] == 0.75


def test_missing_stage_outputs_name_the_command(tmp_path):
    from eval.report_stage import build_report

    empty = tmp_path / "empty_eval"
    empty.mkdir()
    cfg = compose_config(
        "report",
        [
            "stages=[]",
            f"out={tmp_path / 'r'}",
            f"work_dir={tmp_path / 'w'}",
            f"inputs.eval_dir={empty}",
            "print_summary=false",
        ],
    )
    build_report(cfg)
    md = (tmp_path / "r" / "report.md").read_text()
    for title in SECTIONS:
        assert title in md, title
    assert md.count("**Not available:**") == 6
    assert f"{empty}/metrics.json is missing or unreadable" in md and "beast-report stages=[predictor]" in md
    assert "beast-eval-vision backend=oracle out=DIR" in md
    assert "beast missions --make-suite suite.jsonl" in md and "beast missions --file suite.jsonl" in md
    assert "python benchmarks/bench_explore.py" in md and "python benchmarks/bench_predictor.py" in md
    assert "| (no stage ran) | - |" in md


def test_a_failed_stage_names_its_log(tmp_path):
    from eval.report_stage import build_report

    cfg = compose_config(
        "report",
        [
            "stages=[qualitative]",
            f"inputs.bundle_dir={tmp_path / 'no_bundle'}",
            f"out={tmp_path / 'r'}",
            f"work_dir={tmp_path / 'w'}",
            "print_summary=false",
        ],
    )
    build_report(cfg)
    md = (tmp_path / "r" / "report.md").read_text()
    assert "beast parse --file" in md and "failed (exit 2); log" in md and "qualitative.log" in md


def test_the_vision_stage_evaluates_committed_weights_on_unseen_scenes_without_training(tmp_path):
    """``scale.vision.weights``: the packaged detector in the repository is evaluated as it is (no
    training step runs) on scenes rendered from ``scale.vision.first_seed``, every one a test scene."""
    from eval.report_stage import build_report

    cfg = compose_config(
        "report",
        [
            "stages=[vision]",
            "report_scale=ci",
            "scale.vision.scenes=1",
            "scale.vision.first_seed=10007",
            "scale.vision.eval_frames=3",
            "scale.threads=1",
            f"out={tmp_path / 'r'}",
            f"work_dir={tmp_path / 'w'}",
            "print_summary=false",
        ],
    )
    build_report(cfg)
    m = json.loads((tmp_path / "r" / "metrics.json").read_text())
    assert set(m["header"]["stage_seconds"]) == {"vision.render", "vision.eval_oracle", "vision.eval_maskrcnn"}
    summary = json.loads((tmp_path / "w" / "vision_data" / "summary.json").read_text())
    assert summary["scenes"].get("test") == 1 and not summary["scenes"].get("train")
    assert 0.0 <= m["metrics"]["vision.maskrcnn.arena_mAP"] <= 1.0 and m["metrics"]["vision.oracle.arena_mAP"] == 1.0
    md = (tmp_path / "r" / "report.md").read_text()
    assert "Weights: the committed `benchmarks/weights/maskrcnn_4000` (not trained in this run)" in md
    assert "vision scenes from seed 10007" in md


# -- the regression gate ---------------------------------------------------------------------------
@pytest.fixture()
def tol() -> Tolerances:
    return Tolerances.load(CONF_DIR / "report" / "tolerances.yaml")


def test_gate_passes_on_equal_and_within_tolerance_and_fails_beyond(tol):
    ref = {"predictor.compound.full_sequence.paired_acc": 0.90, "exploration.doors.commonsense.median_ged": 0.0}
    assert compare(ref, dict(ref), tol).passed
    within = {"predictor.compound.full_sequence.paired_acc": 0.87, "exploration.doors.commonsense.median_ged": 1.0}
    assert compare(ref, within, tol).passed
    beyond = {"predictor.compound.full_sequence.paired_acc": 0.78, "exploration.doors.commonsense.median_ged": 2.0}
    result = compare(ref, beyond, tol, "ref.json")
    assert not result.passed and [r.metric for r in result.failures] == sorted(ref)  # GED: a rise is a drop
    table = result.markdown()
    assert "| metric | reference | now | drop | tolerance | status |" in table
    assert "| predictor.compound.full_sequence.paired_acc | 0.9000 | 0.7800 | 0.1200 | 0.1000 | regressed |" in table
    assert compare(ref, {**ref, "predictor.compound.full_sequence.paired_acc": 0.99}, tol).passed  # a rise is fine


def test_gate_reports_missing_metrics_and_ignores_timings(tol):
    ref = {"vision.oracle.arena_mAP": 1.0, "timing.vision.train_s": 100.0, "performance.parse_latency_p50_ms": 10.0}
    result = compare(ref, {"timing.vision.train_s": 900.0, "performance.parse_latency_p50_ms": 99.0}, tol)
    assert [(r.metric, r.status) for r in result.failures] == [("vision.oracle.arena_mAP", "missing")]
    assert "| vision.oracle.arena_mAP | 1.0000 | missing | - | 0.0050 | missing |" in result.markdown()


def _reference(path: Path, metrics: dict, onto: str | None = None) -> Path:
    return _write(path, {"scale": "ci", "ontology_hash": onto or ontology_hash(), "metrics": metrics})


def test_gate_on_the_command_line_and_update_reference(built_report, stage_outputs, tmp_path):
    now = json.loads((built_report / "metrics.json").read_text())["metrics"]
    key = "predictor.compound.full_sequence.paired_acc"
    env = {"BEAST_ARTIFACTS": str(tmp_path / "art")}

    ok = _reference(tmp_path / "ok.json", {k: v for k, v in now.items() if not k.startswith("timing.")})
    res = run_cli(_report_args(stage_outputs, tmp_path / "r1", "gate=true", f"reference_file={ok}"), tmp_path, env)
    assert res.returncode == 0, res.stderr[-2000:]
    assert "Gate passed" in res.stdout

    worse = _reference(tmp_path / "worse.json", {key: now[key] + 0.15, "vision.maskrcnn.arena_mAP": 0.5})
    res = run_cli(_report_args(stage_outputs, tmp_path / "r2", "gate=true", f"reference_file={worse}"), tmp_path, env)
    assert res.returncode == 1
    assert f"| {key} | " in res.stdout and "| 0.1500 | 0.1000 | regressed |" in res.stdout
    assert "| vision.maskrcnn.arena_mAP | 0.5000 | missing |" in res.stdout
    assert "Gate FAILED: 2 of 2" in (tmp_path / "r2" / "report.md").read_text()  # the report is still written

    new = tmp_path / "new_ref.json"
    res = run_cli(
        _report_args(stage_outputs, tmp_path / "r3", "update_reference=true", f"reference_file={new}"), tmp_path, env
    )
    assert res.returncode == 0, res.stderr[-2000:]
    ref = json.loads(new.read_text())
    assert ref["scale"] == "ci" and ref["ontology_hash"] == ontology_hash() and ref["metrics"][key] == now[key]
    assert not any(k.startswith(("timing.", "performance.")) for k in ref["metrics"])  # timings are not gated

    # adopting a finished report's numbers: the same reference, without running anything again
    adopted = tmp_path / "adopted.json"
    args = ["-m", "eval.report_stage", "report_scale=ci", "update_reference=true", f"reference_file={adopted}"]
    res = run_cli([*args, f"reference_from={built_report}"], tmp_path, env)
    assert res.returncode == 0, res.stderr[-2000:]
    assert json.loads(adopted.read_text())["metrics"] == ref["metrics"] and "rewrote" in res.stdout
    res = run_cli([*args, f"reference_from={tmp_path}"], tmp_path, env)  # no metrics.json there
    assert res.returncode == 2 and "has no metrics.json" in res.stderr and res.stderr.count("\n") == 1


def test_a_reference_for_another_ontology_is_rejected_in_one_line(tmp_path):
    ref = _reference(tmp_path / "old.json", {"qualitative.paired_acc": 1.0}, onto="0" * 64)
    res = run_cli(["-m", "eval.report_stage", "report_scale=ci", "gate=true", f"reference_file={ref}"], tmp_path)
    assert res.returncode == 2
    assert res.stderr.strip().count("\n") == 0
    assert res.stderr.startswith(f"beast-report: error: reference_file={ref} was made for ontology 000000000000")
    assert "update_reference=true" in res.stderr
    assert not (tmp_path / "artifacts").exists()  # rejected before any work


@pytest.mark.parametrize(
    "override, message",
    [
        ("scale.vision.scenes=0", "scale.vision.scenes=0: must be at least 1"),
        ("stages=[predictor,bogus]", "stages names unknown stages ['bogus']"),
        ("scale.missions.backends=[lidar]", "scale.missions.backends names unknown backends ['lidar']"),
        ("scale.exploration.suites=[attic]", "scale.exploration.suites names unknown suites ['attic']"),
        ("scale.vision.scenes=many", "scale.vision.scenes: Value 'many'"),
        ("scale.vision.sceens=3", "unknown config key scale.vision.sceens"),
        ("scale.vision.weights=benchmarks", "scale.vision.weights=benchmarks: no model.safetensors and config.json"),
    ],
)
def test_bad_config_values_fail_in_one_line(override, message):
    with pytest.raises(StageError, match=None) as e:
        precheck("report", [override], eval.report_stage.validate)
    assert message in str(e.value)


def test_bad_config_on_the_command_line_exits_2(tmp_path):
    res = run_cli(["-m", "eval.report_stage", "gate=true", "update_reference=true"], tmp_path)
    assert res.returncode == 2
    assert (
        res.stderr
        == "beast-report: error: gate=true and update_reference=true together: gate a run, or rewrite the reference\n"
    )
