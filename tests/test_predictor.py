"""The action predictor: probabilities under the affordance mask, decoding, the encoder cache,
overfitting a handful of examples, and resuming a killed training run bit for bit."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import torch

os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TRANSFORMERS_OFFLINE", "1")
os.environ.setdefault("TOKENIZERS_PARALLELISM", "false")

from sim.ontology import default_ontology  # noqa: E402
from sim.stage import StageError, precheck  # noqa: E402
from train.predictor.configuration_predictor import PredictorConfig  # noqa: E402
from train.predictor.evaluation import full_sequence_eval, parallel_eval  # noqa: E402
from train.predictor.modeling_predictor import ActionPredictor  # noqa: E402
from train.predictor.processor_predictor import (  # noqa: E402
    PredictorProcessor,
    encoder_identity,
    load_examples,
)

REPO = Path(__file__).resolve().parent.parent


def make_config(**overrides) -> PredictorConfig:
    onto = default_ontology()
    return PredictorConfig(actions=list(onto.actions), objects=list(onto.objects), **overrides)


def untrained(**overrides) -> ActionPredictor:
    torch.manual_seed(0)
    return ActionPredictor(make_config(**overrides), default_ontology().affordance_mask(), load_encoder=False).eval()


def random_inputs(batch: int = 5, length: int = 9) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(1)
    mask = torch.ones(batch, length, dtype=torch.long)
    mask[0, 4:] = 0  # one padded row
    return {"attention_mask": mask, "encoder_hidden_states": torch.randn(batch, length, 384, generator=g)}


@pytest.fixture(scope="session")
def small_data(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("data") / "small"
    subprocess.run(
        [sys.executable, "-m", "augment.cli", "experiment=small", f"out_dir={out}", "progress=false"],
        cwd=REPO,
        check=True,
        capture_output=True,
    )
    return out


@pytest.fixture(scope="session")
def processor() -> PredictorProcessor:
    return PredictorProcessor(make_config())


# -- the head ----------------------------------------------------------------------------------
def test_impossible_pairs_get_exactly_zero_and_choices_sum_to_one():
    model = untrained()
    step_a = torch.tensor([[-1, 0, 1, 2]] * 5)
    step_o = torch.tensor([[-1, 3, 16, 0]] * 5)
    probs = model(step_actions=step_a, step_objects=step_o, **random_inputs()).exp()  # [B, T, nA * nO + 1]
    assert probs.shape[-1] == model.n_actions * model.n_objects + 1
    torch.testing.assert_close(probs.sum(-1), torch.ones(probs.shape[:2]))
    pairs = probs[..., :-1].reshape(*probs.shape[:2], model.n_actions, model.n_objects)
    illegal = model.affordance_mask == 0
    assert illegal.any()
    assert (pairs[..., illegal] == 0).all()  # exactly zero, not merely small
    assert (pairs[..., ~illegal] > 0).all()


def test_greedy_and_beam_decode_only_legal_pairs():
    onto = default_ontology()
    model = untrained()
    for parses in (
        model.greedy_decode(threshold=0.0, **random_inputs()),
        model.beam_search(3, threshold=0.0, **random_inputs()),
    ):
        assert len(parses) == 5
        for parse in parses:
            assert 1 <= len(parse.actions) <= model.config.max_steps
            assert onto.validate_sequence(parse.actions) is None
            assert 0.0 < parse.confidence <= 1.0
    # the reported confidence is the product of the step probabilities, the EOS step included
    inputs = random_inputs()
    for parses in (model.greedy_decode(threshold=0.0, **inputs), model.beam_search(4, threshold=0.0, **inputs)):
        for b, parse in enumerate(parses):
            a = [-1] + [onto.action_index[x] for x, _ in parse.actions]
            o = [-1] + [onto.object_index[y] for _, y in parse.actions]
            targets = [ai * model.n_objects + oi for ai, oi in zip(a[1:], o[1:], strict=True)] + [model.eos_index]
            row = {k: v[b : b + 1] for k, v in inputs.items()}
            with torch.no_grad():
                log_probs = model(step_actions=torch.tensor([a]), step_objects=torch.tensor([o]), **row)[0]
            expected = log_probs[torch.arange(len(targets)), torch.tensor(targets)].sum().exp()
            assert parse.confidence == pytest.approx(float(expected), rel=1e-4)
    # under the confidence threshold the answer is "unsure"
    assert all(p.actions == [("unsure", "none")] for p in model.greedy_decode(threshold=1.0, **random_inputs()))


# -- the cache -----------------------------------------------------------------------------------
def test_encoder_cache_hits_on_second_run_and_key_follows_encoder_identity(tmp_path, processor):
    texts = ["pick up the mug", "open the fridge", "pick up the mug", "turn left"]
    cache = processor.encoder_cache(tmp_path / "cache")
    first = cache.load_or_encode(texts, "train")
    assert (cache.misses, cache.hits) == (1, 0)
    again = processor.encoder_cache(tmp_path / "cache").load_or_encode(texts, "train")
    assert len(first.texts) == 3  # unique texts
    assert torch.equal(first.get("open the fridge"), again.get("open the fridge"))
    second = processor.encoder_cache(tmp_path / "cache")
    second.load_or_encode(list(reversed(texts)), "train")
    assert (second.misses, second.hits) == (0, 1)
    # the cached states are the encoder's last hidden layer, truncated to the real length
    live = processor.tokenize(["open the fridge"])
    assert first.get("open the fridge").shape == (int(live["attention_mask"].sum()), 384)

    path = processor.config.resolved_encoder_path()
    key = encoder_identity(path, path, 64)
    assert encoder_identity(path, path, 32) != key
    copy = tmp_path / "encoder_copy"
    shutil.copytree(path, copy, ignore=shutil.ignore_patterns("*.safetensors", "*.bin"))
    os.symlink(Path(path) / "model.safetensors", copy / "model.safetensors")
    assert encoder_identity(path, copy, 64) == key  # same tokenizer files, same identity
    tok_cfg = json.loads((copy / "tokenizer_config.json").read_text())
    tok_cfg["model_max_length"] = 128
    (copy / "tokenizer_config.json").write_text(json.dumps(tok_cfg))
    assert encoder_identity(path, copy, 64) != key


# -- learning ------------------------------------------------------------------------------------
def test_overfits_a_handful_of_examples(small_data, processor, tmp_path):
    examples = load_examples(small_data / "train.jsonl", limit=8, seed=3)
    features = processor.encoder_cache(tmp_path / "cache").load_or_encode([e.instruction for e in examples], "few")
    torch.manual_seed(0)
    model = ActionPredictor(make_config(dropout=0.0), default_ontology().affordance_mask(), load_encoder=False)
    optimizer = torch.optim.Adam(model.parameters(), lr=1e-3)
    batch = processor.collate(examples, features)
    for _ in range(300):
        model.train()
        loss = model.loss(
            model(step_actions=batch.step_actions, step_objects=batch.step_objects, **batch.encoder_inputs()),
            batch.targets,
        )
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    assert parallel_eval(model, processor, examples, features)["paired_acc"] == 1.0
    for decode in ("greedy", "beam"):
        metrics = full_sequence_eval(model, processor, examples, features, decode=decode)
        assert metrics == {"action_acc": 1.0, "object_acc": 1.0, "paired_acc": 1.0, "n": 8}
    # the same model runs the encoder itself from token ids
    model.bert = ActionPredictor(make_config(), default_ontology().affordance_mask()).bert
    assert full_sequence_eval(model, processor, examples, cache=None)["paired_acc"] == 1.0


# -- the stage -----------------------------------------------------------------------------------
def test_config_composes_and_rejects_bad_values(small_data):
    from train.cli import validate

    precheck("train", [f"data_dir={small_data}", "experiment=paper"], validate)
    precheck("train", [f"data_dir={small_data}", "experiment=predictor_tiny"], validate)
    with pytest.raises(StageError, match="lr_gamma"):
        precheck("train", [f"data_dir={small_data}", "trainer.lr_gamma=2"], validate)
    with pytest.raises(StageError, match="unknown config key"):
        precheck("train", [f"data_dir={small_data}", "trainer.epoch=2"], validate)


def run_train(args: list[str], artifacts: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "BEAST_ARTIFACTS": str(artifacts)}
    return subprocess.run(
        [sys.executable, "-m", "train.cli", *args], cwd=REPO, env=env, capture_output=True, text=True, timeout=300
    )


def test_resume_after_kill_gives_identical_weights_and_metrics(small_data, tmp_path):
    from safetensors.torch import load_file

    common = [
        f"data_dir={small_data}",
        f"cache_dir={tmp_path / 'cache'}",
        "progress=false",
        "trainer.epochs=2",
        "trainer.finetune_epochs=1",
        "trainer.max_train_examples=96",
        "trainer.batch_size=16",
        "trainer.checkpoint_every_steps=4",
        "trainer.num_threads=1",
        "trainer.eval_splits=[compound]",
        "trainer.max_eval_examples=20",
    ]
    whole = run_train([*common, f"out_dir={tmp_path / 'whole'}"], tmp_path / "art")
    assert whole.returncode == 0, whole.stderr[-2000:]

    resumed = [*common, f"out_dir={tmp_path / 'resumed'}", "trainer.debug_kill_after_steps=9"]
    killed = run_train(resumed, tmp_path / "art")
    assert killed.returncode == -9, killed.stderr[-2000:]  # kill -9 mid-epoch (epoch 2, batch 3 of 6)
    assert not (tmp_path / "resumed").exists()
    assert (tmp_path / "resumed_state" / "LATEST").read_text().startswith("step-000000008")
    again = run_train(resumed, tmp_path / "art")  # the same command again
    assert again.returncode == 0, again.stderr[-2000:]
    assert "resuming" in again.stdout

    a, b = (
        load_file(str(tmp_path / "whole" / "model.safetensors")),
        load_file(str(tmp_path / "resumed" / "model.safetensors")),
    )
    assert a.keys() == b.keys() and all(torch.equal(a[k], b[k]) for k in a)
    metrics = json.loads((tmp_path / "whole" / "metrics.json").read_text())
    assert metrics == json.loads((tmp_path / "resumed" / "metrics.json").read_text())
    assert metrics["steps"] > 9 and metrics["n_train"] == 96
    assert set(metrics["splits"]["compound"]) == {"parallel", "full_sequence"}
    reloaded = ActionPredictor.from_pretrained(tmp_path / "whole", load_encoder=False)
    assert reloaded.config.actions == list(default_ontology().actions)
