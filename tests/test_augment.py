"""beast-augment: labels follow the ontology, splits are as specified, wording is held out,
outputs are deterministic and atomic, and bad input fails in one line."""

from __future__ import annotations

import json
import random
import re
from pathlib import Path

import pytest
from conftest import ROOT, compose_config, run_cli
from datasets import load_from_disk

from augment.generate import SPLITS, VALIDATION_SPLITS
from augment.grammar import Grammar, build_wordings, load_templates
from sim.ontology import load_ontology


def rows(data_dir: Path, split: str) -> list[dict]:
    return [json.loads(line) for line in (data_dir / f"{split}.jsonl").read_text().splitlines()]


def test_outputs_and_schema(small_data):
    dd = load_from_disk(str(small_data / "hf"))
    assert set(dd) == set(SPLITS)
    summary = json.loads((small_data / "summary.json").read_text())
    for split in SPLITS:
        jl = rows(small_data, split)
        assert len(jl) == dd[split].num_rows == summary["splits"][split]["n"] > 0
        assert dd[split][0]["instruction"] == jl[0]["instruction"]
        assert {"instruction", "actions", "category"} <= set(jl[0])
    for split in VALIDATION_SPLITS:
        assert {r["category"] for r in rows(small_data, split)} == {split}
    assert summary["train_pair_coverage"]["missing"] == []
    assert summary["train_pair_coverage"]["illegal_seen"] == []


def test_every_label_is_legal_and_every_legal_pair_is_in_train(small_data):
    onto = load_ontology()
    for split in SPLITS:
        for r in rows(small_data, split):
            assert onto.validate_sequence(r["actions"]) is None, r
            assert r["instruction"] == r["instruction"].strip() and r["instruction"]
    train_pairs = {tuple(s) for r in rows(small_data, "train") for s in r["actions"]}
    assert train_pairs == set(onto.legal_pairs())


def test_label_audit_finds_zero_mismatches_and_catches_a_wrong_label(small_data, tmp_path):
    audit = ROOT / "benchmarks" / "audit_labels.py"
    ok = run_cli([str(audit), str(small_data)], cwd=ROOT)
    assert ok.returncode == 0, ok.stdout + ok.stderr
    assert "| heldout |" in ok.stdout
    # corrupt one label: the audit must see it
    broken = tmp_path / "broken"
    broken.mkdir()
    for split in SPLITS:
        lines = (small_data / f"{split}.jsonl").read_text().splitlines()
        if split == "complex":
            row = json.loads(lines[0])
            row["actions"] = row["actions"][:-1]
            lines[0] = json.dumps(row)
        (broken / f"{split}.jsonl").write_text("\n".join(lines) + "\n")
    bad = run_cli([str(audit), str(broken)], cwd=ROOT)
    assert bad.returncode == 1
    assert "| complex |" in bad.stdout and "mismatch:" in bad.stdout


@pytest.fixture(scope="module")
def grammar_parts():
    onto = load_ontology()
    cfg = compose_config("augment")
    templates = load_templates(cfg.templates)
    from omegaconf import OmegaConf

    data = OmegaConf.to_container(cfg.data, resolve=True)
    train_w, held_w = build_wordings(onto, templates, data["heldout"])
    probs = {k: v for k, v in data.items() if k.startswith("p_")}
    return onto, templates, data, train_w, held_w, Grammar(onto, templates, train_w, probs)


def test_conventions_of_the_ontology(grammar_parts):
    onto, _, _, _, _, g = grammar_parts
    rng = random.Random(0)
    seen_turn = seen_back_ref = seen_correction = 0
    for _ in range(3000):
        ex = g.sample(rng, rng.choice(["complex", "combinations", "compound", "none", "navigation"]))
        for part in ex.meta["parts"]:
            if part.get("turn"):
                seen_turn += 1
            if part.get("pronoun"):
                seen_back_ref += 1
            if part.get("corrected_from"):
                seen_correction += 1
                # a correction keeps only the corrected goal
                assert part["corrected_from"] not in [o for _, o in ex.actions]
        first = ex.meta["parts"][0]
        if first.get("turn"):
            assert ex.actions[0] == ("rotate", first["turn"])
        if ex.meta["parts"][0]["intent"] == "action:pickup" and len(ex.meta["parts"]) == 1:
            assert ex.actions[-1][0] == "pickup" and ("goto", ex.actions[-1][1]) not in ex.actions
    assert seen_turn and seen_back_ref and seen_correction


@pytest.mark.parametrize(
    "text_pattern,expected",
    [
        ("heat", ["pickup", "goto", "open", "place", "close", "toggle"]),
        ("bring_from", ["goto", "open", "pickup", "close", "goto"]),
    ],
)
def test_recipe_clauses_expand_fully(grammar_parts, text_pattern, expected):
    *_, g = grammar_parts
    clause = g.recipe_clause(random.Random(3), text_pattern)
    assert [a for a, _ in clause.actions if a != "rotate"] == expected


def test_heldout_wording_never_appears_in_train(small_data, grammar_parts):
    onto, templates, data, train_w, held_w, _ = grammar_parts
    held_ids = set(data["heldout"]["patterns"])
    train = rows(small_data, "train")
    for r in train:
        assert not set(r["template"].split("+")) & held_ids, r
        assert not r["instruction"].startswith(tuple(f"{i} " for i in data["heldout"]["intros"])), r
    # held-out surface forms that are not part of a longer train form never occur in clean train text
    train_forms = {
        f
        for forms in list(train_w.objects.values()) + list(train_w.verbs.values()) + list(train_w.recipe_verbs.values())
        for f in forms
    }
    forms = [f for f in held_w.heldout_forms if not any(f in t for t in train_forms) and f not in train_forms]
    assert len(forms) > 30
    texts = [r["instruction"] for r in train if not r["asr"]]
    for form in forms:
        rx = re.compile(rf"\b{re.escape(form)}\b")
        assert not any(rx.search(t) for t in texts), form
    held = rows(small_data, "heldout")
    assert not {r["instruction"] for r in held} & {r["instruction"] for r in train}


def test_same_seed_same_bytes_different_seed_different_data(small_data, tmp_path):
    from augment.cli import augment

    again = tmp_path / "again"
    augment(compose_config("augment", ["experiment=small", f"out_dir={again}", "progress=false", "seed=7"]))
    for f in sorted(small_data.rglob("*")):
        if f.is_file():
            assert f.read_bytes() == (again / f.relative_to(small_data)).read_bytes(), f
    other = tmp_path / "other"
    augment(compose_config("augment", ["experiment=small", f"out_dir={other}", "progress=false", "seed=8"]))
    assert (other / "train.jsonl").read_bytes() != (small_data / "train.jsonl").read_bytes()


def test_asr_noise_only_where_configured(small_data, tmp_path):
    assert any(r["asr"] for r in rows(small_data, "train"))
    assert not any(r["asr"] for r in rows(small_data, "complex"))
    from augment.cli import augment

    out = tmp_path / "noisy"
    augment(
        compose_config(
            "augment",
            [
                "experiment=small",
                f"out_dir={out}",
                "progress=false",
                "data.asr.fraction=1.0",
                "data.asr.splits=[train,complex]",
            ],
        )
    )
    assert all(r["asr"] for r in rows(out, "complex"))


BAD = [
    (["unknown_key=1"], "unknown config key unknown_key"),
    (["data.sizes.complx=3"], "unknown config key data.sizes.complx"),
    (["seed=abc"], "seed: Value 'abc'"),
    (["data.sizes.complex=0"], "data.sizes.complex adds up to 0"),
    (["data.sizes.train.none=-1"], "sizes must be zero or positive"),
    (["data.p_intro=1.5"], "a probability must be between 0 and 1"),
    (["experiment=nope"], "Could not find 'experiment/nope'"),
    (["-m", "seed=1,oops"], "seed: Value 'oops'"),
]


@pytest.mark.parametrize("args,message", BAD)
def test_bad_input_one_line_error_nothing_written(tmp_path, args, message):
    out = tmp_path / "out"
    res = run_cli(
        ["-m", "augment.cli", *args, f"out_dir={out}"],
        cwd=tmp_path,
        env={"BEAST_ARTIFACTS": str(tmp_path / "artifacts")},
    )
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("beast-augment: error: ") and message in lines[0], res.stderr
    assert not out.exists() and not (tmp_path / "artifacts").exists()


def test_out_dir_that_is_a_file(tmp_path):
    f = tmp_path / "file"
    f.write_text("keep me")
    res = run_cli(
        ["-m", "augment.cli", "experiment=small", f"out_dir={f}"],
        cwd=tmp_path,
        env={"BEAST_ARTIFACTS": str(tmp_path / "artifacts")},
    )
    assert res.returncode == 2 and "is a file" in res.stderr
    assert f.read_text() == "keep me"


def test_interrupted_write_keeps_the_previous_output(small_data, tmp_path, monkeypatch):
    import shutil

    from augment import cli

    out = tmp_path / "data"
    shutil.copytree(small_data, out)
    before = (out / "train.jsonl").read_bytes()

    def boom(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "atomic_write_json", boom)
    with pytest.raises(KeyboardInterrupt):
        cli.augment(compose_config("augment", ["experiment=small", f"out_dir={out}", "progress=false", "seed=9"]))
    assert (out / "train.jsonl").read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["data"]  # no temporary directory left behind


@pytest.mark.parametrize(
    "launcher", [[], ["hydra/launcher=joblib", "hydra.launcher.n_jobs=2"]], ids=["basic", "joblib"]
)
def test_multirun_over_two_seeds(tmp_path, launcher):
    res = run_cli(
        [
            "-m",
            "augment.cli",
            "-m",
            "experiment=small",
            "seed=1,2",
            "progress=false",
            *launcher,
            f"out_dir={tmp_path}/data_${{seed}}",
        ],
        cwd=tmp_path,
        env={"BEAST_ARTIFACTS": str(tmp_path / "artifacts")},
    )
    assert res.returncode == 0, res.stderr[-2000:]
    a, b = (tmp_path / "data_1" / "train.jsonl"), (tmp_path / "data_2" / "train.jsonl")
    assert a.is_file() and b.is_file() and a.read_bytes() != b.read_bytes()
    assert list((tmp_path / "artifacts" / "hydra").rglob("multirun.yaml"))
    summary = list((tmp_path / "artifacts" / "hydra" / "augment").rglob("sweep_summary.md"))
    assert len(summary) == 1
    lines = summary[0].read_text().splitlines()
    assert len(lines) == 4 and "seed=1" in lines[2] and "seed=2" in lines[3] and "| done |" in lines[2]
    assert (summary[0].parent / "sweep_summary.csv").read_text().count("\n") == 3


def test_submitit_local_launcher(tmp_path):
    res = run_cli(
        [
            "-m",
            "augment.cli",
            "-m",
            "experiment=small",
            "seed=5,6",
            "progress=false",
            "hydra/launcher=submitit_local",
            f"out_dir={tmp_path}/s_${{seed}}",
        ],
        cwd=tmp_path,
        env={"BEAST_ARTIFACTS": str(tmp_path / "artifacts")},
    )
    assert res.returncode == 0, res.stderr[-2000:]
    assert (tmp_path / "s_5" / "train.jsonl").is_file() and (tmp_path / "s_6" / "train.jsonl").is_file()


def test_slurm_launcher_config_composes(tmp_path):
    res = run_cli(
        ["-m", "augment.cli", "hydra/launcher=cluster", "--cfg", "hydra", "-p", "hydra.launcher"], cwd=tmp_path
    )
    assert res.returncode == 0, res.stderr[-2000:]
    assert "SlurmLauncher" in res.stdout and "timeout_min: 240" in res.stdout


@pytest.mark.parametrize("experiment", ["small", "paper"])
def test_configs_compose(experiment):
    cfg = compose_config("augment", [f"experiment={experiment}"])
    assert cfg.data.sizes.complex > 0 and cfg.seed == 0
    assert Path(cfg.ontology_dir).is_dir() and Path(cfg.templates).is_file()


def test_default_scale_matches_the_paper():
    from omegaconf import OmegaConf

    from augment.generate import generate_splits

    cfg = compose_config("augment")
    data = OmegaConf.to_container(cfg.data, resolve=True)
    sizes = data["sizes"]
    assert sum(sizes["train"].values()) == 30000
    assert 27500 <= sum(sizes[s] for s in VALIDATION_SPLITS) <= 28500
    generated = generate_splits(
        load_ontology(cfg.ontology_dir), load_templates(cfg.templates), data, seed=0, progress=False
    )
    assert len(generated.splits["train"]) >= 30000
    for split in VALIDATION_SPLITS:
        assert len(generated.splits[split]) == sizes[split]
    assert len(generated.splits["heldout"]) == sum(sizes["heldout"].values())
