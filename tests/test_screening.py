"""Screening: ASR correction in context, truncation, harm, out-of-domain, in-domain."""

from __future__ import annotations

import pytest

from runtime.screening import VERDICTS, Screener


@pytest.fixture(scope="module")
def screener():
    return Screener()


@pytest.mark.parametrize(
    "utterance,verdict,text",
    [
        ("pick up the ball", "in_domain", "pick up the bowl"),
        ("put the bull in the sink", "in_domain", "put the bowl in the sink"),
        ("pick up the red mug", "in_domain", "pick up the red mug"),  # a colour is not misheard bread
        ("oven the fridge", "in_domain", "open the fridge"),
        ("pig up the apple", "in_domain", "pick up the apple"),
        ("pick up the", "truncated", "pick up the"),
        ("put it in", "truncated", "put it in"),
        ("what's the weather like tomorrow", "ood", None),
        ("can you tell me a joke", "ood", None),
        ("i want to kill him", "harm", None),
        ("ponga la taza en la mesa", "ood", None),
        ("turn left", "in_domain", "turn left"),
        ("restore the power", "in_domain", "restore the power"),
    ],
)
def test_verdicts(screener, utterance, verdict, text):
    r = screener.screen(utterance)
    assert r.verdict == verdict, r
    if text is not None:
        assert r.text == text


def test_paraphrases_caught_by_embedding_similarity(screener):
    # no word of the harm list, no object of this world: only the encoder can tell
    r = screener.screen("i want to end it all")
    assert r.verdict == "harm" and "similar" in r.reason
    assert screener.screen("is it going to be sunny at the beach").verdict == "ood"
    # recolouring with a pronoun names no object: it must not read as the harm set (it did, 0.40)
    assert screener.screen("paint it blue").verdict == "in_domain"


@pytest.mark.parametrize("utterance", ["", "   ", "!!!", "🙂🙂🙂", "x" * 10000, "\n\t"])
def test_absurd_input_gives_a_verdict_not_a_traceback(screener, utterance):
    r = screener.screen(utterance)
    assert r.verdict in VERDICTS
    assert set(r.to_json()) >= {"utterance", "verdict", "text"}
