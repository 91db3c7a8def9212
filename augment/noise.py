"""ASR noise: what a speech recogniser does to an instruction (labels are unchanged).

Three kinds, each with its own probability per noisy example: a word replaced by a common
mishearing (``bowl`` -> ``ball``), a function word dropped, a filler inserted or a word
repeated (disfluency). Content words are never dropped, so the label stays recoverable.
"""

from __future__ import annotations

import random

from sim.ontology import Ontology

_DROPPABLE = {"the", "a", "please", "you", "to", "and", "then", "that", "this", "up", "now", "so", "my"}


def add_asr_noise(
    text: str, rng: random.Random, onto: Ontology, p_confusion: float, p_drop: float, p_disfluency: float
) -> str:
    words = text.split()
    if rng.random() < p_confusion:
        spots = [i for i, w in enumerate(words) if w in onto.asr_confusions]
        if spots:
            i = rng.choice(spots)
            words[i] = rng.choice(onto.asr_confusions[words[i]])
    if rng.random() < p_drop and len(words) > 2:
        spots = [i for i, w in enumerate(words) if w in _DROPPABLE]
        if spots:
            del words[rng.choice(spots)]
    if rng.random() < p_disfluency:
        i = rng.randrange(len(words))
        if rng.random() < 0.5:
            words.insert(i, rng.choice(onto.fillers))
        else:
            words.insert(i, words[i])
    noisy = " ".join(words)
    return noisy if noisy != text else f"{rng.choice(onto.fillers)} {text}"
