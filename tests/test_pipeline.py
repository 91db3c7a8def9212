"""beast-pipeline runs augment, train (packaging the bundle) and eval in order, small."""

from __future__ import annotations

import json

from conftest import THREADS, run_cli


def test_pipeline_small_end_to_end(tmp_path):
    art = tmp_path / "artifacts"
    res = run_cli(
        [
            "-m",
            "eval.pipeline",
            'augment=["experiment=small","progress=false"]',
            f'train=["experiment=predictor_tiny","progress=false","trainer.num_threads={THREADS}"]',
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


def test_train_sweep_with_joblib_writes_a_summary_table(small_data, tmp_path):
    art = tmp_path / "artifacts"
    res = run_cli(
        [
            "-m",
            "train.cli",
            "-m",
            "model.d_model=32,64",
            f"data_dir={small_data}",
            f"out_dir={tmp_path}/pred_${{model.d_model}}",
            "package=false",
            f"cache_dir={tmp_path / 'cache'}",
            "progress=false",
            "trainer.epochs=1",
            "trainer.finetune_epochs=0",
            "trainer.max_train_examples=64",
            "trainer.eval_splits=[compound]",
            "trainer.max_eval_examples=10",
            "trainer.num_threads=1",
            "hydra/launcher=joblib",
            "hydra.launcher.n_jobs=2",
        ],
        cwd=tmp_path,
        env={"BEAST_ARTIFACTS": str(art)},
    )
    assert res.returncode == 0, res.stderr[-3000:]
    md = list((art / "hydra" / "train").rglob("sweep_summary.md"))
    assert len(md) == 1
    text = md[0].read_text()
    assert "model.d_model=32" in text and "model.d_model=64" in text
    assert "splits.compound.full_sequence.paired_acc" in text.splitlines()[0]
    assert (tmp_path / "pred_32" / "model.safetensors").is_file() and (
        tmp_path / "pred_64" / "model.safetensors"
    ).is_file()
