"""Instructions for executed missions, and the ``trajectory_train`` / ``trajectory_val`` splits.

The expert of :mod:`sim.missions` completes a mission; this module writes what a person might
have said to ask for it, in three styles, with wording of its own
(``conf/grammar/trajectory_instructions.yaml``, not the augmentation templates):

- ``goal``: the state wanted, "the bread on the table should be warm and on the shelf",
- ``high_level``: the task, "warm the bread and leave it on the shelf",
- ``step_by_step``: every executed step, "go to the bread, pick up the bread, go to the microwave, ...".

Every row pairs the instruction with the full executed action sequence (including the ``goto``
steps the robot needed), in the augmented data's schema (``instruction``, ``actions``,
``category="trajectory"``, ``template``, ``asr``, ``meta``). :func:`write_trajectory_splits` adds
the two splits to an augment output directory: ``<split>.jsonl`` and the ``hf/`` DatasetDict,
replaced atomically so the other splits stay as they were. Episodes are split by scene seed, so
no scene appears in both splits.
"""

from __future__ import annotations

import json
import random
from collections import Counter
from pathlib import Path
from typing import TYPE_CHECKING, Any

import yaml

from sim.files import atomic_directory, atomic_write_json, atomic_write_text
from sim.ontology import Ontology

if TYPE_CHECKING:  # pragma: no cover
    from sim.missions import Episode

STYLES = ("goal", "high_level", "step_by_step")
TRAJECTORY_SPLITS = ("trajectory_train", "trajectory_val")
CATEGORY = "trajectory"
DEFAULT_PHRASES = Path(__file__).resolve().parent.parent / "conf" / "grammar" / "trajectory_instructions.yaml"


class TrajectoryError(ValueError):
    """Bad input to the trajectory writer; one line says what."""


def load_phrases(path: str | Path | None = None) -> dict[str, Any]:
    path = Path(path or DEFAULT_PHRASES)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as e:
        raise TrajectoryError(f"{path}: cannot read the trajectory phrases ({e.__class__.__name__})") from None
    for key in ("goal", "high_level", "steps", "where", "connectors"):
        if key not in (data or {}):
            raise TrajectoryError(f"{path}: missing section {key!r}")
    return data


# -- wording -----------------------------------------------------------------------------------
class InstructionWriter:
    """Draws one instruction per style for an episode; the draw is seeded by the episode."""

    def __init__(self, onto: Ontology, phrases: dict[str, Any]):
        self.onto, self.ph = onto, phrases

    def name(self, rng: random.Random, instance: str) -> str:
        from sim.objects import instance_symbol

        symbol = instance if instance in self.onto.object_index else instance_symbol(instance)
        forms = self.onto.object_synonyms.get(symbol) or (symbol.replace("_", " "),)
        if len(forms) > 1 and rng.random() < float(self.ph.get("p_synonym", 0.0)):
            return rng.choice(forms[1:])
        return forms[0]

    @staticmethod
    def preposition(receptacle: str | None) -> str:
        from sim.missions import preposition

        return preposition(receptacle)

    def target_phrase(self, rng: random.Random, episode: Episode, with_source: bool) -> str:
        m = episode.mission
        words = []
        if m.target_colour and rng.random() < float(self.ph.get("p_colour", 0.0)):
            words.append(m.target_colour)
        words.append(self.name(rng, m.target))
        if with_source and m.source and m.source_relation in self.ph["where"]:
            where = rng.choice(self.ph["where"][m.source_relation])
            words.append(where.format(S=self.name(rng, m.source)))
        return " ".join(words)

    def fill(self, rng: random.Random, pattern: str, episode: Episode, with_source: bool) -> str:
        m = episode.mission
        values = {
            "X": self.target_phrase(rng, episode, with_source) if m.target else "",
            "R": self.name(rng, m.destination) if m.destination else "",
            "P": self.preposition(m.destination),
            "D": self.name(rng, m.device) if m.device else "",
            "C": m.colour or "",
            "Y": self.name(rng, m.destination) if m.destination else "",
        }
        return pattern.format(**values)

    def mission_patterns(self, style: str, episode: Episode) -> list[str]:
        entry = self.ph[style][episode.mission.type]
        return entry[episode.mission.device] if isinstance(entry, dict) else entry

    def step_by_step(self, rng: random.Random, episode: Episode) -> str:
        parts = []
        for step in episode.steps:
            options = self.ph["steps"][step.action]
            if isinstance(options, dict):
                options = options.get(step.symbol) or next(iter(options.values()))
            colour = step.target.removeprefix("button_") if step.target.startswith("button_") else ""
            parts.append(
                rng.choice(options).format(O=self.name(rng, step.target), P=self.preposition(step.target), C=colour)
            )
        text = parts[0]
        for part in parts[1:]:
            text += rng.choice(self.ph["connectors"]) + part
        return text

    def instructions(self, episode: Episode, styles: tuple[str, ...] = STYLES) -> list[tuple[str, str, int]]:
        """``(style, text, pattern index)`` per style; deterministic for an episode."""
        out = []
        for style in styles:
            rng = random.Random(f"trajectory:{episode.mission.type}:{episode.mission.seed}:{style}")
            if style == "step_by_step":
                out.append((style, self.step_by_step(rng, episode), 0))
                continue
            patterns = self.mission_patterns(style, episode)
            k = rng.randrange(len(patterns))
            with_source = style == "goal" and episode.mission.type != "find_hidden"
            out.append((style, _tidy(self.fill(rng, patterns[k], episode, with_source)), k))
        return out


def _tidy(text: str) -> str:
    return " ".join(text.split())


# -- rows and splits ---------------------------------------------------------------------------
def episode_rows(writer: InstructionWriter, episode: Episode, styles: tuple[str, ...] = STYLES) -> list[dict]:
    """Rows in the augmented data's schema; ``meta`` keeps the mission and how it was worded."""
    if not episode.success:
        raise TrajectoryError(f"{episode.mission.type} seed {episode.mission.seed}: only kept episodes make rows")
    m = episode.mission
    rows = []
    for style, text, k in writer.instructions(episode, styles):
        meta = {
            "mission": m.type,
            "scene_seed": m.seed,
            "style": style,
            "target": m.target,
            "destination": m.destination,
            "device": m.device,
            "colour": m.colour,
            "goals": [[*g.predicate] if g.holds else ["not", *g.predicate] for g in m.goals],
            "adjusted": list(m.adjusted),
            "statuses": [s.status for s in episode.steps],
        }
        rows.append(
            {
                "instruction": text,
                "actions": [list(a) for a in episode.actions],
                "category": CATEGORY,
                "template": f"trajectory.{style}.{m.type}.{k}",
                "asr": False,
                "meta": json.dumps(meta, sort_keys=True),
            }
        )
    return rows


def split_of(scene_seed: int, val_fraction: float) -> str:
    """The split a scene seed belongs to (every episode of that scene goes there)."""
    return (
        "trajectory_val"
        if random.Random(f"trajectory-split:{scene_seed}").random() < val_fraction
        else ("trajectory_train")
    )


def split_rows(rows: list[dict], val_fraction: float) -> dict[str, list[dict]]:
    out: dict[str, list[dict]] = {s: [] for s in TRAJECTORY_SPLITS}
    for row in rows:
        out[split_of(json.loads(row["meta"])["scene_seed"], val_fraction)].append(row)
    return out


def _features():
    from datasets import Features, Sequence, Value

    return Features(
        {
            "instruction": Value("string"),
            "actions": Sequence(Sequence(Value("string"))),
            "category": Value("string"),
            "template": Value("string"),
            "asr": Value("bool"),
            "meta": Value("string"),
        }
    )


def write_trajectory_splits(data_dir: str | Path, splits: dict[str, list[dict]]) -> Path:
    """Add ``trajectory_train``/``trajectory_val`` to ``data_dir`` (an augment output dir, or a new one).

    ``<split>.jsonl`` files are written atomically; ``hf/`` is loaded, given the two splits
    (replacing earlier trajectory splits), saved to a temporary directory and renamed over the
    old one, so an interruption leaves the previous DatasetDict whole.
    """
    import datasets
    from datasets import Dataset, DatasetDict, load_from_disk

    datasets.disable_progress_bars()
    data_dir = Path(data_dir)
    if data_dir.exists() and not data_dir.is_dir():
        raise TrajectoryError(f"data_dir={data_dir} is a file; give a directory")
    unknown = set(splits) - set(TRAJECTORY_SPLITS)
    if unknown:
        raise TrajectoryError(f"unknown trajectory splits {sorted(unknown)}; use {list(TRAJECTORY_SPLITS)}")
    hf = data_dir / "hf"
    existing: dict[str, Dataset] = {}
    features = _features()
    if hf.exists():
        try:
            loaded = load_from_disk(str(hf))
        except Exception as e:  # a half-written or foreign directory: say so in one line
            raise TrajectoryError(f"{hf} is not a datasets DatasetDict ({e.__class__.__name__})") from None
        if not isinstance(loaded, DatasetDict):
            raise TrajectoryError(f"{hf} holds a single Dataset, not the augment DatasetDict")
        existing = dict(loaded)
        first = next((d for s, d in existing.items() if s not in TRAJECTORY_SPLITS), None)
        if first is not None and set(first.features) != set(features):
            raise TrajectoryError(
                f"{hf}: its columns {sorted(first.features)} are not the augment schema {sorted(features)}"
            )
        if first is not None:
            features = first.features
    data_dir.mkdir(parents=True, exist_ok=True)
    for split in TRAJECTORY_SPLITS:
        rows = splits.get(split, [])
        atomic_write_text(data_dir / f"{split}.jsonl", "".join(json.dumps(r, sort_keys=True) + "\n" for r in rows))
    new = {split: Dataset.from_list(splits.get(split, []), features=features) for split in TRAJECTORY_SPLITS}
    with atomic_directory(hf) as tmp:
        DatasetDict({**{k: v for k, v in existing.items() if k not in new}, **new}).save_to_disk(str(tmp))
    atomic_write_json(data_dir / "trajectory_summary.json", summarise(splits))
    return data_dir


def summarise(splits: dict[str, list[dict]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for split, rows in splits.items():
        metas = [json.loads(r["meta"]) for r in rows]
        out[split] = {
            "n": len(rows),
            "scenes": len({m["scene_seed"] for m in metas}),
            "by_mission": dict(sorted(Counter(m["mission"] for m in metas).items())),
            "by_style": dict(sorted(Counter(m["style"] for m in metas).items())),
            "mean_length": round(sum(len(r["actions"]) for r in rows) / max(len(rows), 1), 3),
        }
    return out
