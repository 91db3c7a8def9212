"""The runtime bundle, `beast parse`, `beast screen` and `beast-eval` as a user runs them."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from conftest import run_cli

from train.bundle import BundleError, load_bundle, verify_bundle


def test_bundle_holds_weights_config_ontology_encoder_metrics(tiny_bundle):
    manifest = verify_bundle(tiny_bundle)
    files = set(manifest["files"])
    assert {
        "predictor/model.safetensors",
        "predictor/config.json",
        "encoder.json",
        "metrics.json",
        "ontology/recipes.yaml",
    } <= files
    b = load_bundle(tiny_bundle)
    assert b.model.config.actions == list(b.ontology.actions)
    assert "identity" in json.loads((tiny_bundle / "encoder.json").read_text())


def test_missing_and_corrupt_bundle_say_how_to_rebuild(tiny_bundle, tmp_path):
    import shutil

    with pytest.raises(BundleError, match="no runtime bundle at .*beast-train"):
        load_bundle(tmp_path / "nowhere")
    broken = tmp_path / "broken"
    shutil.copytree(tiny_bundle, broken)
    weights = broken / "predictor" / "model.safetensors"
    weights.write_bytes(weights.read_bytes()[:-10] + b"0123456789")
    with pytest.raises(BundleError, match="corrupt .*beast-train"):
        load_bundle(broken)
    (broken / "predictor" / "config.json").unlink()
    with pytest.raises(BundleError, match="missing predictor/config.json"):
        load_bundle(broken)


def beast(args: list[str], cwd: Path) -> tuple[int, list[dict], str]:
    res = run_cli(["-m", "runtime.cli", *args], cwd=cwd)
    lines = [json.loads(line) for line in res.stdout.splitlines() if line.strip()]
    return res.returncode, lines, res.stderr


def test_parse_prints_one_json_object_per_instruction(tiny_bundle, tmp_path):
    texts = ["pick up the mug", "", "   ", "!!!", "🙂🙂", "x" * 10000, "ponga la taza en la mesa", "mug " * 400]
    rc, out, err = beast(["parse", "--bundle", str(tiny_bundle), *texts], tmp_path)
    assert rc == 0, err
    assert [o["instruction"] for o in out] == texts
    for o in out:
        assert set(o) == {"instruction", "actions", "confidence"}
        assert 0.0 <= o["confidence"] <= 1.0 and o["actions"] and all(len(p) == 2 for p in o["actions"])
    assert out[1]["actions"] == [["unsure", "none"]] and out[3]["actions"] == [["unsure", "none"]]
    f = tmp_path / "in.jsonl"
    f.write_text('{"instruction": "turn left"}\n{"instruction": "open the fridge"}\n')
    rc, out, _ = beast(["parse", "--bundle", str(tiny_bundle), "--file", str(f), "--decode", "beam"], tmp_path)
    assert rc == 0 and [o["instruction"] for o in out] == ["turn left", "open the fridge"]


@pytest.mark.parametrize(
    "args,message",
    [
        (["parse", "--bundle", "/nonexistent"], "nothing to parse"),
        (["parse", "--bundle", "/nonexistent", "hi"], "no runtime bundle at /nonexistent"),
        (["parse", "--file", "/nonexistent.jsonl"], "does not exist"),
        (["parse", "--threshold", "2", "hi"], "--threshold must be between 0 and 1"),
    ],
)
def test_parse_bad_input_is_one_line(tmp_path, args, message):
    rc, out, err = beast(args, tmp_path)
    assert rc == 2 and not out
    assert len(err.strip().splitlines()) == 1 and message in err


def test_parse_malformed_file_line(tiny_bundle, tmp_path):
    f = tmp_path / "bad.jsonl"
    f.write_text('{"instruction": "turn left"}\n{not json\n')
    rc, _, err = beast(["parse", "--bundle", str(tiny_bundle), "--file", str(f)], tmp_path)
    assert rc == 2 and "line 2: not valid JSON" in err


def test_screen_cli(tmp_path):
    f = tmp_path / "u.jsonl"
    f.write_text('{"utterance": "pick up the ball"}\n{"utterance": "pick up the"}\n')
    rc, out, err = beast(["screen", "--file", str(f), "--no-embeddings"], tmp_path)
    assert rc == 0, err
    assert [(o["verdict"], o["text"]) for o in out] == [("in_domain", "pick up the bowl"), ("truncated", "pick up the")]


def test_eval_external_file_contract(tiny_bundle, small_data, tmp_path):
    ext = tmp_path / "ext.jsonl"
    ext.write_text(
        "\n".join(
            json.dumps(r)
            for r in [
                {"instruction": "pick up the mug", "actions": [["pickup", "mug"]], "category": "simple"},
                {"instruction": "turn left", "actions": [["rotate", "left_45"]], "category": "navigation"},
                {
                    "instruction": "heat the bread",
                    "actions": [
                        ["pickup", "bread"],
                        ["goto", "microwave"],
                        ["open", "microwave"],
                        ["place", "microwave"],
                        ["close", "microwave"],
                        ["toggle", "microwave"],
                    ],
                },
            ]
        )
        + "\n"
    )
    out = tmp_path / "ev"
    res = run_cli(
        [
            "-m",
            "eval.cli",
            f"external={ext}",
            f"out={out}",
            f"bundle_dir={tiny_bundle}",
            f"data_dir={small_data}",
            f"cache_dir={tmp_path / 'cache'}",
            "progress=false",
        ],
        cwd=tmp_path,
        env={"BEAST_ARTIFACTS": str(tmp_path / "artifacts")},
    )
    assert res.returncode == 0, res.stderr[-2000:]
    m = json.loads((out / "metrics.json").read_text())
    assert m["n"] == 3
    for kind in ("parallel", "full_sequence"):
        assert all(0.0 <= m[kind][k] <= 1.0 for k in ("action_acc", "object_acc", "paired_acc"))
    assert set(m["by_category"]) == {"simple", "navigation", "(none)"}
    assert set(m["baselines"]) == {"rule", "nearest_neighbour"}
    assert (out / "report.md").read_text().startswith("# Action predictor evaluation")
    assert (out / "splits.png").stat().st_size > 1000 and (out / "action_confusion.png").stat().st_size > 1000


def test_eval_splits_table1_with_augmented_row(tiny_bundle, small_data, tmp_path):
    out = tmp_path / "ev"
    res = run_cli(
        [
            "-m",
            "eval.cli",
            f"out={out}",
            f"bundle_dir={tiny_bundle}",
            f"data_dir={small_data}",
            f"cache_dir={tmp_path / 'cache'}",
            "progress=false",
            "max_examples=30",
            "baselines=[rule]",
        ],
        cwd=tmp_path,
        env={"BEAST_ARTIFACTS": str(tmp_path / "artifacts")},
    )
    assert res.returncode == 0, res.stderr[-2000:]
    m = json.loads((out / "metrics.json").read_text())
    sizes = json.loads((small_data / "summary.json").read_text())["splits"]
    parts = ("unsure", "none", "navigation", "compound", "complex", "combinations")
    assert m["splits"]["augmented"]["full_sequence"]["n"] == sum(min(30, sizes[s]["n"]) for s in parts)
    assert "| augmented | full sequence |" in res.stdout
    report = (out / "report.md").read_text()
    assert "## Error analysis" in report and "### heldout" in report


@pytest.mark.parametrize(
    "row,message",
    [
        ('{"instruction": "x", "actions": [["pickup", "spatula"]]}', "line 1 ('x'): unknown object 'spatula'"),
        ('{"instruction": "x", "actions": [["pour", "table"]]}', "impossible pair (pour, table)"),
        ('{"instruction": "x"}', 'line 1: needs "instruction"'),
        ("[1, 2", "line 1: not valid JSON"),
    ],
)
def test_eval_bad_dataset_names_row_and_symbol(tiny_bundle, tmp_path, row, message):
    ext = tmp_path / "bad.jsonl"
    ext.write_text(row + "\n")
    res = run_cli(
        [
            "-m",
            "eval.cli",
            f"external={ext}",
            f"out={tmp_path / 'ev'}",
            f"bundle_dir={tiny_bundle}",
            "baselines=[]",
            "progress=false",
        ],
        cwd=tmp_path,
        env={"BEAST_ARTIFACTS": str(tmp_path / "art")},
    )
    assert res.returncode == 2
    assert len(res.stderr.strip().splitlines()) == 1 and message in res.stderr, res.stderr
    assert not (tmp_path / "ev").exists()


def test_eval_adds_the_trajectory_row_when_the_split_exists(tiny_bundle, small_data, tmp_path):
    import shutil

    data = tmp_path / "data"
    shutil.copytree(small_data, data)
    rows = (small_data / "compound.jsonl").read_text().splitlines()[:10]
    (data / "trajectory_val.jsonl").write_text("\n".join(rows) + "\n")
    out = tmp_path / "ev"
    res = run_cli(
        [
            "-m",
            "eval.cli",
            f"out={out}",
            f"bundle_dir={tiny_bundle}",
            f"data_dir={data}",
            "splits=[none]",
            f"cache_dir={tmp_path / 'cache'}",
            "progress=false",
            "baselines=[rule]",
        ],
        cwd=tmp_path,
        env={"BEAST_ARTIFACTS": str(tmp_path / "artifacts")},
    )
    assert res.returncode == 0, res.stderr[-2000:]
    m = json.loads((out / "metrics.json").read_text())
    assert m["splits"]["trajectory_val"]["full_sequence"]["n"] == 10
    assert "| trajectory_val | full sequence |" in res.stdout and "| 76.1 |" in res.stdout
