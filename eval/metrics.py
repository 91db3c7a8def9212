"""Action-prediction metrics of the BEAST paper's Table 1.

- Parallel evaluation (teacher forced): every decoder step, end-of-sequence included, is
  scored on its own; action, object and paired (both right) accuracy over all steps.
- Full-sequence evaluation (autoregressive): a sequence counts only if every step and the
  length are right; action accuracy asks only the action sequence to be right, object
  accuracy only the object sequence, paired accuracy both.

All accuracies are fractions in [0, 1].
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence

Pair = tuple[str, str]
EOS: Pair = ("eos", "eos")


def full_sequence_metrics(gold: Sequence[Sequence[Pair]], pred: Sequence[Sequence[Pair]]) -> dict[str, float]:
    if len(gold) != len(pred):
        raise ValueError(f"{len(gold)} gold sequences but {len(pred)} predictions")
    n = len(gold)
    if n == 0:
        return {"action_acc": 0.0, "object_acc": 0.0, "paired_acc": 0.0, "n": 0}
    act = obj = both = 0
    for g, p in zip(gold, pred, strict=True):
        g, p = [tuple(s) for s in g], [tuple(s) for s in p]
        a_ok = [s[0] for s in g] == [s[0] for s in p]
        o_ok = [s[1] for s in g] == [s[1] for s in p]
        act += a_ok
        obj += o_ok
        both += g == p
    return {"action_acc": act / n, "object_acc": obj / n, "paired_acc": both / n, "n": n}


def parallel_metrics(gold_steps: Sequence[Pair], pred_steps: Sequence[Pair]) -> dict[str, float]:
    """Per-step scores of teacher-forced predictions (one prediction per gold step)."""
    if len(gold_steps) != len(pred_steps):
        raise ValueError(f"{len(gold_steps)} gold steps but {len(pred_steps)} predictions")
    n = len(gold_steps)
    if n == 0:
        return {"action_acc": 0.0, "object_acc": 0.0, "paired_acc": 0.0, "n": 0}
    act = sum(g[0] == p[0] for g, p in zip(gold_steps, pred_steps, strict=True))
    obj = sum(g[1] == p[1] for g, p in zip(gold_steps, pred_steps, strict=True))
    both = sum(tuple(g) == tuple(p) for g, p in zip(gold_steps, pred_steps, strict=True))
    return {"action_acc": act / n, "object_acc": obj / n, "paired_acc": both / n, "n": n}


def teacher_forced_steps_of(sequences: Sequence[Sequence[Pair]]) -> list[Pair]:
    """The gold steps that parallel evaluation scores: every pair, then end-of-sequence."""
    return [tuple(s) for seq in sequences for s in [*seq, EOS]]


def step_confusions(
    gold: Sequence[Sequence[Pair]], pred: Sequence[Sequence[Pair]], top: int = 20
) -> list[tuple[str, str, int]]:
    """The most frequent (gold action, predicted action) confusions, position by position."""
    counts: Counter[tuple[str, str]] = Counter()
    for g, p in zip(gold, pred, strict=True):
        g_actions = [s[0] for s in g] + ["eos"]
        p_actions = [s[0] for s in p] + ["eos"]
        for i in range(max(len(g_actions), len(p_actions))):
            ga = g_actions[i] if i < len(g_actions) else "(none)"
            pa = p_actions[i] if i < len(p_actions) else "(none)"
            if ga != pa:
                counts[(ga, pa)] += 1
    return [(g, p, c) for (g, p), c in counts.most_common(top)]
