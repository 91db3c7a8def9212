"""Training of the action predictor: the paper's recipe, resumable after ``kill -9``.

Recipe (Section 3.4): Adam, lr 1e-4 with a multiplicative schedule (one factor per epoch),
``epochs`` teacher-forced epochs on the training split, then ``finetune_epochs`` on the training
examples that full-sequence greedy decoding got wrong (skipped if there are none). The one
schedule runs on through both phases.

Resuming: the data order of an epoch is a function of (seed, phase, epoch) only, and a
checkpoint (every ``checkpoint_every_steps`` and at each epoch end) holds the weights, the
optimizer and scheduler, every RNG state and the position in the epoch. Rerunning the same
command after an interruption skips the batches already done and ends with the same weights
and metrics as an uninterrupted run (same seed, same thread count).
"""

from __future__ import annotations

import hashlib
import json
import os
import random
import shutil
import signal
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from hydra.utils import instantiate
from omegaconf import DictConfig, OmegaConf
from tqdm import tqdm

from sim.files import atomic_directory, atomic_write_json, atomic_write_text
from sim.ontology import load_ontology
from sim.stage import StageError
from train.predictor.configuration_predictor import PredictorConfig
from train.predictor.evaluation import full_sequence_eval, parallel_eval, predict, score_sequences, sequence_correct
from train.predictor.modeling_predictor import WEIGHTS_NAME, ActionPredictor
from train.predictor.processor_predictor import CachedEncodings, Example, check_examples, load_examples
from train.state import claim_state_dir

PHASES = ("train", "finetune")
LATEST = "LATEST"  # file in state_dir naming the newest complete checkpoint
# trainer keys that may change between an interrupted run and its resumption
_RESUME_FREE_KEYS = (
    "checkpoint_every_steps",
    "num_threads",
    "eval_splits",
    "max_eval_examples",
    "eval_batch_size",
    "debug_kill_after_steps",
)


@dataclass
class Progress:
    """Where a run stands; saved as progress.json in every checkpoint."""

    fingerprint: str
    phase: int = 0  # index into PHASES
    epoch: int = 0  # epochs done in this phase
    batches_done: int = 0  # batches done in the current epoch
    global_step: int = 0
    loss_sum: float = 0.0  # over the current epoch's batches
    epoch_losses: dict[str, list[float]] = field(default_factory=lambda: {p: [] for p in PHASES})
    finetune_indices: list[int] | None = None  # train examples wrong after phase one
    before_finetune: dict[str, float] | None = None  # train full-sequence accuracy then


def seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed % 2**32)
    torch.manual_seed(seed)


def epoch_order(seed: int, phase: str, epoch: int, n: int) -> list[int]:
    """The shuffled order of one epoch: depends on nothing but its arguments."""
    g = torch.Generator().manual_seed(hash_int(f"{seed}/{phase}/{epoch}"))
    return torch.randperm(n, generator=g).tolist()


def hash_int(text: str) -> int:
    return int(hashlib.sha256(text.encode()).hexdigest()[:15], 16)


def config_fingerprint(cfg: DictConfig, examples: list[Example]) -> str:
    """What must be equal for a checkpoint to be resumed: recipe, model, seed and training data."""
    trainer = {k: v for k, v in OmegaConf.to_container(cfg.trainer, resolve=True).items() if k not in _RESUME_FREE_KEYS}
    data = hashlib.sha256(json.dumps([[e.instruction, e.actions] for e in examples]).encode()).hexdigest()
    parts = {
        "seed": int(cfg.seed),
        "trainer": trainer,
        "model": OmegaConf.to_container(cfg.model, resolve=True),
        "train_data": data,
    }
    return hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()[:20]


# -- checkpoints --------------------------------------------------------------------------------
def save_checkpoint(
    state_dir: Path,
    model: ActionPredictor,
    optimizer: torch.optim.Optimizer,
    scheduler: torch.optim.lr_scheduler.LRScheduler,
    progress: Progress,
) -> Path:
    """One directory per checkpoint, written atomically; then LATEST points at it; then old ones go."""
    from safetensors.torch import save_file

    name = f"step-{progress.global_step:09d}-p{progress.phase}e{progress.epoch}b{progress.batches_done}"
    target = state_dir / name
    with atomic_directory(target) as tmp:
        save_file(model.trainable_state_dict(), str(tmp / WEIGHTS_NAME))
        torch.save(
            {
                "optimizer": optimizer.state_dict(),
                "scheduler": scheduler.state_dict(),
                "rng": {"torch": torch.get_rng_state(), "numpy": np.random.get_state(), "python": random.getstate()},
            },
            tmp / "trainer.pt",
        )
        atomic_write_json(tmp / "progress.json", asdict(progress))
    atomic_write_text(state_dir / LATEST, name + "\n")
    for old in state_dir.glob("step-*"):
        if old.name != name and old.is_dir():
            shutil.rmtree(old, ignore_errors=True)
    return target


def load_checkpoint(
    state_dir: Path,
    model: ActionPredictor,
    optimizer: torch.optim.Optimizer,
    scheduler: torch.optim.lr_scheduler.LRScheduler,
) -> Progress | None:
    from safetensors.torch import load_file

    pointer = state_dir / LATEST
    if not pointer.is_file():
        return None
    ckpt = state_dir / pointer.read_text().strip()
    model.load_trainable_state_dict(load_file(str(ckpt / WEIGHTS_NAME)))
    state = torch.load(ckpt / "trainer.pt", weights_only=False)
    optimizer.load_state_dict(state["optimizer"])
    scheduler.load_state_dict(state["scheduler"])
    torch.set_rng_state(state["rng"]["torch"])
    np.random.set_state(state["rng"]["numpy"])
    random.setstate(state["rng"]["python"])
    return Progress(**json.loads((ckpt / "progress.json").read_text()))


def read_progress(state_dir: Path) -> Progress | None:
    pointer = state_dir / LATEST
    if not pointer.is_file():
        return None
    return Progress(**json.loads((state_dir / pointer.read_text().strip() / "progress.json").read_text()))


# -- the work function ----------------------------------------------------------------------------
def build_model_config(cfg: DictConfig) -> PredictorConfig:
    """The model section of the run config, with vocabularies from the ontology and the encoder width."""
    from transformers import AutoConfig

    model_cfg: PredictorConfig = instantiate(cfg.model, _convert_="all")
    onto = load_ontology(cfg.ontology_dir)
    model_cfg.actions, model_cfg.objects = list(onto.actions), list(onto.objects)
    model_cfg.encoder_hidden_size = int(AutoConfig.from_pretrained(model_cfg.resolved_encoder_path()).hidden_size)
    return model_cfg


def train_predictor(cfg: DictConfig) -> dict[str, Any]:
    """Train (and fine-tune on mistakes), evaluate, write ``out_dir``; returns the metrics."""
    from train.predictor.processor_predictor import PredictorProcessor

    tr = cfg.trainer
    if tr.num_threads > 0:
        torch.set_num_threads(int(tr.num_threads))
    seed = int(cfg.seed)
    seed_everything(seed)
    t_start = time.perf_counter()

    onto = load_ontology(cfg.ontology_dir)
    model_cfg = build_model_config(cfg)
    processor = PredictorProcessor(model_cfg)
    data_dir = Path(cfg.data_dir)
    examples = load_examples(data_dir / "train.jsonl", int(tr.max_train_examples), seed)
    # the trajectory split (beast-trajectory), when the data dir has one, trains beside the augmented data
    trajectory = data_dir / "trajectory_train.jsonl"
    if trajectory.is_file():
        examples += load_examples(trajectory, int(tr.max_train_examples), seed)
    try:
        check_examples(examples, onto, model_cfg.max_steps, str(data_dir / "train.jsonl"))
    except ValueError as e:
        raise StageError(str(e)) from e

    frozen = model_cfg.freeze_encoder
    cache = processor.encoder_cache(cfg.cache_dir, progress=bool(cfg.progress)) if frozen else None
    features = cache.load_or_encode([e.instruction for e in examples], "train") if cache else None

    model = ActionPredictor(model_cfg, onto.affordance_mask(), load_encoder=not frozen)
    params = [p for p in model.parameters() if p.requires_grad]
    optimizer = torch.optim.Adam(params, lr=float(tr.lr))
    gamma = float(tr.lr_gamma)
    scheduler = torch.optim.lr_scheduler.MultiplicativeLR(optimizer, lr_lambda=lambda _epoch: gamma)

    state_dir = Path(cfg.state_dir)
    fingerprint = config_fingerprint(cfg, examples)
    previous = claim_state_dir(state_dir, bool(cfg.resume), fingerprint, read_progress)
    progress = load_checkpoint(state_dir, model, optimizer, scheduler) if previous else None
    resumed = progress is not None
    progress = progress or Progress(fingerprint)
    if resumed and progress.phase >= len(PHASES):
        print(f"{state_dir} holds a finished run ({progress.global_step} steps): evaluating and writing it")
    elif resumed:
        print(
            f"resuming from {state_dir} at step {progress.global_step} "
            f"({PHASES[progress.phase]} epoch {progress.epoch + 1}, batch {progress.batches_done})"
        )
    kill_at = int(tr.debug_kill_after_steps) if not resumed else 0

    def checkpoint() -> None:
        save_checkpoint(state_dir, model, optimizer, scheduler, progress)

    steps_this_run = examples_this_run = 0
    t_train = 0.0
    n_epochs = {"train": int(tr.epochs), "finetune": int(tr.finetune_epochs)}
    batch_size = int(tr.batch_size)
    for phase_index, phase in enumerate(PHASES):
        if phase_index < progress.phase:
            continue
        if phase == "train":
            subset = list(range(len(examples)))
        else:
            if progress.finetune_indices is None:
                progress.finetune_indices, progress.before_finetune = find_mistakes(
                    model, processor, examples, features, int(tr.eval_batch_size), bool(cfg.progress)
                )
                checkpoint()  # the mistakes are part of the state: never recomputed on resume
            subset = progress.finetune_indices
            if not subset:
                print("no training example is wrong after the first phase: fine-tuning skipped")
        for epoch in range(progress.epoch, n_epochs[phase] if subset else 0):
            order = [subset[i] for i in epoch_order(seed, phase, epoch, len(subset))]
            batches = [order[i : i + batch_size] for i in range(0, len(order), batch_size)]
            model.train()
            bar = tqdm(
                range(progress.batches_done, len(batches)),
                total=len(batches),
                initial=progress.batches_done,
                desc=f"{phase} {epoch + 1}/{n_epochs[phase]}",
                unit="batch",
                disable=not cfg.progress,
            )
            for k in bar:
                t0 = time.perf_counter()
                batch = processor.collate([examples[i] for i in batches[k]], features)
                log_probs = model(
                    step_actions=batch.step_actions, step_objects=batch.step_objects, **batch.encoder_inputs()
                )
                loss = model.loss(log_probs, batch.targets)
                optimizer.zero_grad(set_to_none=True)
                loss.backward()
                optimizer.step()
                t_train += time.perf_counter() - t0
                steps_this_run += 1
                examples_this_run += len(batches[k])
                progress.loss_sum += loss.item()
                progress.batches_done = k + 1
                progress.global_step += 1
                bar.set_postfix(loss=f"{progress.loss_sum / progress.batches_done:.4f}")
                if tr.checkpoint_every_steps > 0 and progress.global_step % tr.checkpoint_every_steps == 0:
                    checkpoint()
                if kill_at and progress.global_step == kill_at:  # test hook: a real kill -9, mid-epoch
                    os.kill(os.getpid(), signal.SIGKILL)
            bar.close()
            scheduler.step()
            progress.epoch_losses[phase].append(progress.loss_sum / max(1, len(batches)))
            progress.epoch, progress.batches_done, progress.loss_sum = epoch + 1, 0, 0.0
            checkpoint()
        progress.phase, progress.epoch = phase_index + 1, 0
    checkpoint()

    model.eval()
    metrics: dict[str, Any] = {
        "n_train": len(examples),
        "steps": progress.global_step,
        "train_loss": (progress.epoch_losses["train"] or [None])[-1],
        "finetune_loss": (progress.epoch_losses["finetune"] or [None])[-1],
        "epoch_losses": progress.epoch_losses,
        "n_finetune_examples": len(progress.finetune_indices or []),
        "train_full_sequence_before_finetune": progress.before_finetune,
        "splits": evaluate_splits(model, processor, cfg, cache),
    }
    model.save_pretrained(cfg.out_dir)
    atomic_write_json(Path(cfg.out_dir) / "metrics.json", metrics)
    atomic_write_text(Path(cfg.out_dir) / "train_config.yaml", OmegaConf.to_yaml(cfg, resolve=True))
    timing = {
        "seconds_total": time.perf_counter() - t_start,
        "train_seconds": t_train,
        "train_steps_this_run": steps_this_run,
        "train_examples_per_second": examples_this_run / t_train if t_train else None,
    }
    print(summary_table(metrics))
    if t_train:
        print(
            f"trained {steps_this_run} steps ({examples_this_run} examples) in {t_train:.1f}s: "
            f"{timing['train_examples_per_second']:.0f} examples/s"
        )
    print(f"wrote {cfg.out_dir} (model.safetensors, config.json, metrics.json)")
    return {**metrics, "timing": timing}


def find_mistakes(
    model: ActionPredictor,
    processor,
    examples: list[Example],
    features: CachedEncodings | None,
    batch_size: int,
    show: bool,
) -> tuple[list[int], dict[str, float]]:
    """Indices of the training examples that full-sequence greedy decoding gets wrong (the paper's recipe)."""
    model.eval()
    parses = predict(
        model,
        processor,
        [e.instruction for e in examples],
        features,
        "greedy",
        threshold=0.0,
        batch_size=batch_size,
        progress=show,
    )
    wrong = [i for i, (e, p) in enumerate(zip(examples, parses, strict=True)) if not sequence_correct(e, p)]
    return wrong, score_sequences(examples, parses)


def evaluate_splits(model: ActionPredictor, processor, cfg: DictConfig, cache) -> dict[str, Any]:
    """Parallel and full-sequence accuracy of every split in ``trainer.eval_splits``."""
    out: dict[str, Any] = {}
    tr = cfg.trainer
    for split in tr.eval_splits:
        path = Path(cfg.data_dir) / f"{split}.jsonl"
        examples = load_examples(path, int(tr.max_eval_examples), int(cfg.seed))
        feats = cache.load_or_encode([e.instruction for e in examples], split) if cache else None
        fits = [e for e in examples if model.config.max_steps >= len(e.actions) > 0]  # longer: wrong, not scorable
        out[split] = {
            "parallel": parallel_eval(model, processor, fits, feats, int(tr.eval_batch_size)),
            "full_sequence": full_sequence_eval(model, processor, examples, feats, batch_size=int(tr.eval_batch_size)),
        }
    return out


def summary_table(metrics: dict[str, Any]) -> str:
    lines = [
        f"train loss {metrics['train_loss']}, fine-tune loss {metrics['finetune_loss']} "
        f"on {metrics['n_finetune_examples']} mistakes, {metrics['steps']} steps"
    ]
    if metrics["splits"]:
        lines.append(
            f"{'split':<14}{'n':>7}  {'par act':>8}{'par obj':>8}{'par pair':>9}  "
            f"{'seq act':>8}{'seq obj':>8}{'seq pair':>9}"
        )
        for split, m in metrics["splits"].items():
            p, s = m["parallel"], m["full_sequence"]
            lines.append(
                f"{split:<14}{s['n']:>7}  {p['action_acc']:>8.3f}{p['object_acc']:>8.3f}"
                f"{p['paired_acc']:>9.3f}  {s['action_acc']:>8.3f}{s['object_acc']:>8.3f}"
                f"{s['paired_acc']:>9.3f}"
            )
    return "\n".join(lines)
