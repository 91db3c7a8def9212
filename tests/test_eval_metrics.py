"""Table 1 metrics and the keyword/rule baseline."""

from __future__ import annotations

import pytest

from eval.baselines import KeywordRuleParser
from eval.metrics import EOS, full_sequence_metrics, parallel_metrics, step_confusions, teacher_forced_steps_of
from sim.ontology import load_ontology


def test_full_sequence_needs_every_step_and_the_length():
    gold = [[("pickup", "mug")], [("goto", "sink"), ("clean", "sink")], [("toggle", "lamp")]]
    pred = [[("pickup", "mug")], [("goto", "sink")], [("toggle", "microwave")]]
    m = full_sequence_metrics(gold, pred)
    assert m["paired_acc"] == pytest.approx(1 / 3)
    assert m["action_acc"] == pytest.approx(2 / 3)  # the third has the right actions, wrong object
    assert m["object_acc"] == pytest.approx(1 / 3)
    with pytest.raises(ValueError):
        full_sequence_metrics(gold, pred[:2])


def test_parallel_scores_each_step_including_eos():
    steps = teacher_forced_steps_of([[("pickup", "mug")], [("goto", "sink")]])
    assert steps == [("pickup", "mug"), EOS, ("goto", "sink"), EOS]
    m = parallel_metrics(steps, [("pickup", "cup"), EOS, ("goto", "sink"), ("clean", "sink")])
    assert m["action_acc"] == 0.75 and m["object_acc"] == 0.5 and m["paired_acc"] == 0.5


def test_step_confusions():
    conf = step_confusions([[("pickup", "mug")]], [[("goto", "mug"), ("pickup", "mug")]])
    assert ("pickup", "goto", 1) in conf and ("eos", "pickup", 1) in conf


@pytest.mark.parametrize(
    "text,expected",
    [
        ("go to the cabinet and open it", [("goto", "cabinet"), ("open", "cabinet")]),
        (
            "please microwave the bread",
            load_ontology().expand("heat", {"X": "bread"}),
        ),
        ("turn around", [("rotate", "around")]),
        ("pick up the mug, no, the cup", [("pickup", "cup")]),
        ("let's juggle the mug", [("unsure", "none")]),
        ("put it down", [("place", "none")]),
        (
            "bring me the milk from the fridge",
            [("goto", "fridge"), ("open", "fridge"), ("pickup", "milk"), ("close", "fridge"), ("goto", "previous")],
        ),
        ("grab the apple to your left", [("rotate", "left_45"), ("pickup", "apple")]),
    ],
)
def test_keyword_rule_parser(text, expected):
    assert KeywordRuleParser(load_ontology()).parse(text) == expected
