"""The paper's two evaluations of the action predictor (Table 1), batched.

- Parallel evaluation: teacher forced; every step is scored on its own, the EOS step included
  (as action ``eos`` and object ``eos``).
- Full-sequence evaluation: autoregressive; a sequence counts only if all its steps and its
  length are right. ``action_acc`` is the share of sequences whose action sequence is entirely
  right, ``object_acc`` likewise for objects, ``paired_acc`` both.

All accuracies are fractions in [0, 1].
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from tqdm import tqdm

from train.predictor.modeling_predictor import IGNORE, ActionPredictor, Parse
from train.predictor.processor_predictor import CachedEncodings, Example, PredictorProcessor


def _share(n: int, total: int) -> float:
    return n / total if total else 0.0


@torch.no_grad()
def parallel_eval(
    model: ActionPredictor,
    processor: PredictorProcessor,
    examples: Sequence[Example],
    cache: CachedEncodings | None = None,
    batch_size: int = 256,
) -> dict[str, float]:
    model.eval()
    n_obj, eos = model.n_objects, model.eos_index
    steps = action_ok = object_ok = paired_ok = 0
    for batch in processor.batches(examples, batch_size, cache):
        log_probs = model(
            step_actions=batch.step_actions, step_objects=batch.step_objects, **batch.encoder_inputs()
        )  # [B, T, V]
        pred, gold = log_probs.argmax(-1), batch.targets  # [B, T]
        real = gold != IGNORE
        # EOS is its own "action" and "object": use an index no pair has
        pa = torch.where(pred == eos, -1, pred // n_obj)
        po = torch.where(pred == eos, -1, pred % n_obj)
        ga = torch.where(gold == eos, -1, gold // n_obj)
        go = torch.where(gold == eos, -1, gold % n_obj)
        a_ok, o_ok = (pa == ga) & real, (po == go) & real
        steps += int(real.sum())
        action_ok += int(a_ok.sum())
        object_ok += int(o_ok.sum())
        paired_ok += int((a_ok & o_ok).sum())
    return {
        "action_acc": _share(action_ok, steps),
        "object_acc": _share(object_ok, steps),
        "paired_acc": _share(paired_ok, steps),
        "n_steps": steps,
        "n": len(examples),
    }


@torch.no_grad()
def predict(
    model: ActionPredictor,
    processor: PredictorProcessor,
    texts: Sequence[str],
    cache: CachedEncodings | None = None,
    decode: str = "greedy",
    beam_size: int = 4,
    threshold: float | None = None,
    batch_size: int = 256,
    progress: bool = False,
) -> list[Parse]:
    """Decode every text (``decode`` is ``greedy`` or ``beam``); ``threshold`` as in the model."""
    if decode not in ("greedy", "beam"):
        raise ValueError(f"decode={decode!r}: use 'greedy' or 'beam'")
    model.eval()
    out: list[Parse] = []
    starts = range(0, len(texts), batch_size)
    for start in tqdm(starts, desc=f"decode ({decode})", unit="batch", disable=not progress, leave=False):
        inputs = processor.encoder_inputs(texts[start : start + batch_size], cache)
        if decode == "greedy":
            out.extend(model.greedy_decode(threshold=threshold, **inputs))
        else:
            out.extend(model.beam_search(beam_size, threshold=threshold, **inputs))
    return out


def score_sequences(examples: Sequence[Example], parses: Sequence[Parse]) -> dict[str, float]:
    action_ok = object_ok = paired_ok = 0
    for ex, parse in zip(examples, parses, strict=True):
        a_ok = [a for a, _ in parse.actions] == [a for a, _ in ex.actions]
        o_ok = [o for _, o in parse.actions] == [o for _, o in ex.actions]
        action_ok += a_ok
        object_ok += o_ok
        paired_ok += a_ok and o_ok
    n = len(examples)
    return {
        "action_acc": _share(action_ok, n),
        "object_acc": _share(object_ok, n),
        "paired_acc": _share(paired_ok, n),
        "n": n,
    }


def sequence_correct(example: Example, parse: Parse) -> bool:
    return [tuple(p) for p in parse.actions] == [tuple(p) for p in example.actions]


def full_sequence_eval(
    model: ActionPredictor,
    processor: PredictorProcessor,
    examples: Sequence[Example],
    cache: CachedEncodings | None = None,
    decode: str = "greedy",
    beam_size: int = 4,
    threshold: float = 0.0,
    batch_size: int = 256,
) -> dict[str, float]:
    """Autoregressive accuracy; ``threshold`` 0 scores the raw decode (the paper's setting)."""
    parses = predict(
        model, processor, [ex.instruction for ex in examples], cache, decode, beam_size, threshold, batch_size
    )
    return score_sequences(examples, parses)
