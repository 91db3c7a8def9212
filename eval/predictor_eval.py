"""Evaluate the packaged action predictor and the two baselines (the BEAST paper's Table 1).

``evaluate_predictor(cfg)`` is the work function behind ``beast-eval``. In split mode it
scores every validation split of ``data_dir`` plus ``augmented`` (the union of the six
in-distribution validation splits, as the paper's "Augmented Dataset" row); with
``external=F.jsonl`` it scores that file overall and by category (DESIGN.md contract).
"""

from __future__ import annotations

import hashlib
import random
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

import yaml
from omegaconf import DictConfig

from eval.baselines import KeywordRuleParser, NearestNeighbourParser, mean_pooled
from eval.metrics import full_sequence_metrics, step_confusions
from sim.files import read_jsonl
from sim.stage import StageError

AUGMENTED_PARTS = ("unsure", "none", "navigation", "compound", "complex", "combinations")


def read_examples(path: Path, onto, max_examples: int = 0, seed: int = 0) -> list:
    """Rows of a JSONL file as predictor Examples; any bad row is a one-line error naming it."""
    from train.predictor.processor_predictor import Example

    try:
        rows = read_jsonl(path)
    except (FileNotFoundError, ValueError) as e:
        raise StageError(str(e)) from e
    out = []
    for i, row in rows:
        if not isinstance(row, dict) or not isinstance(row.get("instruction"), str) or "actions" not in row:
            raise StageError(f'{path} line {i}: needs "instruction" (a string) and "actions" ([[action, object], ...])')
        acts = row["actions"]
        if not isinstance(acts, list) or not acts or not all(isinstance(s, list) and len(s) == 2 for s in acts):
            raise StageError(f"{path} line {i}: actions must be a non-empty list of [action, object] pairs")
        problem = onto.validate_sequence(acts)
        if problem is not None:
            raise StageError(f"{path} line {i} ({row['instruction'][:60]!r}): {problem}")
        out.append(Example(row["instruction"], tuple((a, o) for a, o in acts), str(row.get("category", ""))))
    if not out:
        raise StageError(f"{path} has no examples")
    if 0 < max_examples < len(out):
        keep = sorted(random.Random(seed).sample(range(len(out)), max_examples))
        out = [out[i] for i in keep]
    return out


def _combine(parts: list[dict[str, float]], weight: str) -> dict[str, float]:
    total = sum(p[weight] for p in parts)
    out = {
        k: sum(p[k] * p[weight] for p in parts) / total if total else 0.0
        for k in ("action_acc", "object_acc", "paired_acc")
    }
    out[weight] = total
    if weight == "n_steps":
        out["n"] = sum(p["n"] for p in parts)
    return out


def score_source(bundle, examples: list, feats, cfg: DictConfig) -> dict[str, Any]:
    """Parallel and full-sequence metrics, predictions, confusions and failures of one source."""
    from train.predictor.evaluation import parallel_eval, predict

    model, processor = bundle.model, bundle.processor
    fits = [e for e in examples if model.config.max_steps >= len(e.actions)]
    parallel = parallel_eval(model, processor, fits, feats, int(cfg.batch_size)) if fits else None
    parses = predict(
        model,
        processor,
        [e.instruction for e in examples],
        feats,
        str(cfg.decode),
        int(cfg.beam_size),
        threshold=0.0,
        batch_size=int(cfg.batch_size),
    )
    gold = [list(e.actions) for e in examples]
    pred = [[tuple(a) for a in p.actions] for p in parses]
    failures = [
        {
            "instruction": e.instruction,
            "gold": [list(s) for s in e.actions],
            "predicted": [list(s) for s in p],
            "confidence": round(parse.confidence, 4),
        }
        for e, p, parse in zip(examples, pred, parses, strict=True)
        if [tuple(s) for s in e.actions] != p
    ]
    return {
        "parallel": parallel,
        "full_sequence": full_sequence_metrics(gold, pred),
        "confusions": [list(c) for c in step_confusions(gold, pred, int(cfg.confusions))],
        "failures": failures[: int(cfg.failures_per_split)],
        "n_failures": len(failures),
        "_pred": pred,
        "_gold": gold,
    }


def evaluate_predictor(cfg: DictConfig) -> dict[str, Any]:
    from train.bundle import BundleError, load_bundle

    t0 = time.perf_counter()
    try:
        bundle = load_bundle(cfg.bundle_dir)
    except BundleError as e:
        raise StageError(str(e)) from e
    onto, model = bundle.ontology, bundle.model
    cache = (
        bundle.processor.encoder_cache(cfg.cache_dir, progress=bool(cfg.progress))
        if model.config.freeze_encoder
        else None
    )

    if cfg.external:
        path = Path(cfg.external)
        sources = {"external": read_examples(path, onto, int(cfg.max_examples), int(cfg.seed))}
    else:
        data = Path(cfg.data_dir)
        splits = list(cfg.splits)
        if (data / "trajectory_val.jsonl").is_file() and "trajectory_val" not in splits:
            splits.append("trajectory_val")  # the paper's "Trajectory Dataset" row, once beast-trajectory ran
        sources = {s: read_examples(data / f"{s}.jsonl", onto, int(cfg.max_examples), int(cfg.seed)) for s in splits}

    results: dict[str, Any] = {}
    encoded: dict[str, Any] = {}  # cached encoder states per source, reused by the nearest-neighbour baseline
    for name, examples in sources.items():
        texts = [e.instruction for e in examples]
        tag = name if name != "external" else "external-" + hashlib.sha256(str(cfg.external).encode()).hexdigest()[:8]
        feats = cache.load_or_encode(texts, tag) if cache else None
        encoded[name] = feats
        results[name] = score_source(bundle, examples, feats, cfg)
        if name == "external":
            by_cat = defaultdict(list)
            for i, e in enumerate(examples):
                by_cat[e.category or "(none)"].append(i)
            results[name]["by_category"] = {
                cat: full_sequence_metrics(
                    [results[name]["_gold"][i] for i in idx], [results[name]["_pred"][i] for i in idx]
                )
                for cat, idx in sorted(by_cat.items())
            }

    if not cfg.external and all(s in results for s in AUGMENTED_PARTS):
        parts = [results[s] for s in AUGMENTED_PARTS]
        results["augmented"] = {
            "parallel": _combine([p["parallel"] for p in parts if p["parallel"]], "n_steps"),
            "full_sequence": _combine([p["full_sequence"] for p in parts], "n"),
        }

    baselines = _baselines(cfg, bundle, sources, cache, encoded)
    paper = yaml.safe_load(Path(cfg.paper_table).read_text()) if cfg.paper_table else {}
    metrics = {
        "bundle": str(cfg.bundle_dir),
        "decode": str(cfg.decode),
        "splits": {k: {kk: vv for kk, vv in v.items() if not kk.startswith("_")} for k, v in results.items()},
        "baselines": baselines,
        "paper": paper,
        "seconds": round(time.perf_counter() - t0, 2),
    }
    if cfg.external:
        ext = metrics["splits"]["external"]
        metrics.update(
            {
                "n": ext["full_sequence"]["n"],
                "parallel": ext["parallel"],
                "full_sequence": ext["full_sequence"],
                "by_category": ext["by_category"],
            }
        )
    metrics["_raw"] = results  # for the report's plots; not written
    return metrics


def _baselines(cfg: DictConfig, bundle, sources: dict[str, list], cache, encoded: dict[str, Any]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    gold = {name: [list(e.actions) for e in ex] for name, ex in sources.items()}
    if "rule" in cfg.baselines:
        parser = KeywordRuleParser(bundle.ontology)
        out["rule"] = {
            name: full_sequence_metrics(gold[name], [parser.parse(e.instruction) for e in ex])
            for name, ex in sources.items()
        }
    if "nearest_neighbour" in cfg.baselines:
        train_path = Path(cfg.data_dir) / "train.jsonl"
        if not train_path.is_file():
            raise StageError(
                f"the nearest-neighbour baseline needs {train_path}; set data_dir= or drop it from baselines="
            )
        train = read_examples(train_path, bundle.ontology, int(cfg.nn_train_examples), int(cfg.seed))
        texts = [e.instruction for e in train]
        if cache is not None:
            # the train shard is the one beast-train wrote: no second encoding of 30,000 texts
            bank = cache.load_or_encode(texts, "train")
            for feats in encoded.values():
                bank = bank.merge(feats)
            embed = mean_pooled(bank)
            nn = NearestNeighbourParser(embed, texts, [e.actions for e in train])
        else:
            nn = NearestNeighbourParser.from_encoder(
                bundle.model.config.resolved_encoder_path(), texts, [e.actions for e in train]
            )
        out["nearest_neighbour"] = {
            name: full_sequence_metrics(gold[name], nn.parse_batch([e.instruction for e in ex]))
            for name, ex in sources.items()
        }
    for name in out.values():
        parts = [name[s] for s in AUGMENTED_PARTS if s in name]
        if len(parts) == len(AUGMENTED_PARTS):
            name["augmented"] = _combine(parts, "n")
    return out
