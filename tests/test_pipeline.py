"""beast-pipeline runs augment, train (packaging the bundle) and eval in order, small."""

from __future__ import annotations

import json

from conftest import run_cli


def test_pipeline_small_end_to_end(tmp_path):
    art = tmp_path / "artifacts"
    res = run_cli(
        [
            "-m",
            "eval.pipeline",
            'augment=["experiment=small","progress=false"]',
            'train=["experiment=predictor_tiny","progress=false","trainer.num_threads=2"]',
            'eval=["max_examples=20","baselines=[rule]","progress=false"]',
        ],
        cwd=tmp_path,
        env={"BEAST_ARTIFACTS": str(art)},
    )
    assert res.returncode == 0, res.stderr[-3000:]
    assert "wall time per stage: augment" in res.stdout
    assert (art / "data" / "train.jsonl").is_file() and (art / "runtime" / "manifest.json").is_file()
    reports = list((art / "reports" / "predictor").glob("*/metrics.json"))
    assert len(reports) == 1 and "augmented" in json.loads(reports[0].read_text())["splits"]


def test_pipeline_stops_at_a_failing_stage(tmp_path):
    res = run_cli(
        ["-m", "eval.pipeline", "stages=[train]", 'train=["data_dir=/nonexistent"]'],
        cwd=tmp_path,
        env={"BEAST_ARTIFACTS": str(tmp_path / "art")},
    )
    assert res.returncode == 2
    assert "beast-train: error: data_dir=/nonexistent has no train.jsonl" in res.stderr
    assert "beast-pipeline: error: stage train failed" in res.stderr
