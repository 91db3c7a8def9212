"""Training of the vision model: Mask R-CNN from scratch on the rendered frames, resumable.

Step-based: the batch of step ``t`` (frames and transforms) and the torch RNG of that step are
functions of (seed, t) only, and a checkpoint (every ``checkpoint_every_steps``, at the end, and
when ``max_minutes`` runs out) holds the weights, the optimizer and scheduler and the step. Running
the same command again continues where it stopped. AdamW with a linear warm-up and a cosine decay.

Outputs: ``out_dir/model.safetensors`` + ``config.json`` (class list included) + ``metrics.json``;
with ``package=true`` also the runtime copy at ``runtime_dir`` (see :func:`package_vision`).
"""

from __future__ import annotations

import hashlib
import json
import math
import shutil
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf

from sim.files import atomic_directory, atomic_write_json, atomic_write_text
from sim.stage import StageError
from train.state import claim_state_dir
from train.vision.configuration_maskrcnn import MaskRCNNConfig
from train.vision.modeling_maskrcnn import WEIGHTS_NAME, VisionModel
from train.vision.processor_maskrcnn import Augment, MaskRCNNProcessor
from train.vision.render_dataset import VisionDatasetError, load_index, load_split

LATEST = "LATEST"
# trainer keys that may change between an interrupted run and its resumption
_RESUME_FREE_KEYS = ("checkpoint_every_steps", "num_threads", "max_minutes", "debug_stop_after_steps", "device")


@dataclass
class Progress:
    fingerprint: str
    step: int = 0
    losses: list[float] = field(default_factory=list)  # mean total loss per logged window
    seconds: float = 0.0


def _hash_int(text: str) -> int:
    return int(hashlib.sha256(text.encode()).hexdigest()[:15], 16)


def fingerprint(cfg: DictConfig, stems: list[str]) -> str:
    trainer = {k: v for k, v in OmegaConf.to_container(cfg.trainer, resolve=True).items() if k not in _RESUME_FREE_KEYS}
    parts = {
        "seed": int(cfg.seed),
        "trainer": trainer,
        "model": OmegaConf.to_container(cfg.model, resolve=True),
        "data": hashlib.sha256(json.dumps(stems).encode()).hexdigest(),
    }
    if cfg.get("init_from"):
        parts["init_from"] = str(cfg.init_from)
    return hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()[:20]


def repeat_factors(frames: list, threshold: float) -> np.ndarray:
    """LVIS repeat-factor sampling weights: frame ``i`` is drawn ``max(1, sqrt(t / f_c))`` times as often,
    ``f_c`` the fraction of training frames that show class ``c`` (the rarest class in the frame counts).
    ``threshold`` <= 0: uniform."""
    if threshold <= 0 or not frames:
        return np.ones(len(frames))
    shown = [set(f.classes.values()) for f in frames]
    freq: dict[str, int] = {}
    for cs in shown:
        for c in cs:
            freq[c] = freq.get(c, 0) + 1
    n = len(frames)
    return np.asarray(
        [max([1.0] + [math.sqrt(threshold / (freq[c] / n)) for c in cs]) for cs in shown], dtype=np.float64
    )


def init_weights(model: VisionModel, directory: Path, config: MaskRCNNConfig) -> None:
    """Start from an earlier checkpoint's weights (``init_from``): same classes and architecture."""
    from train.vision.configuration_maskrcnn import ClassListMismatch

    if not (directory / "model.safetensors").is_file():
        raise StageError(f"init_from={directory} has no model.safetensors; give a beast-train-vision out_dir")
    try:
        earlier = VisionModel.from_pretrained(directory, class_names=config.class_names)
    except (ClassListMismatch, ValueError) as e:
        raise StageError(f"init_from={directory}: {e}; train from scratch (init_from='') or match its model") from e
    if earlier.config.backbone != config.backbone:
        raise StageError(f"init_from={directory} is a {earlier.config.backbone} model, this run a {config.backbone}")
    model.load_state_dict(earlier.state_dict())


def build_config(cfg: DictConfig, dataset_classes: list[str]) -> MaskRCNNConfig:
    data = OmegaConf.to_container(cfg.model, resolve=True)
    config = MaskRCNNConfig.from_dict(data)
    if not config.class_names:
        config.class_names = list(dataset_classes)
    elif config.class_names != list(dataset_classes):
        raise StageError(f"model.class_names differs from the dataset's class list ({len(dataset_classes)} classes)")
    return config


def lr_factor(step: int, total: int, warmup: int) -> float:
    if step < warmup:
        return (step + 1) / warmup
    return 0.5 * (1 + math.cos(math.pi * min(1.0, (step - warmup) / max(1, total - warmup))))


def save_checkpoint(state_dir: Path, model: VisionModel, optimizer, scheduler, progress: Progress) -> Path:
    from safetensors.torch import save_file

    name = f"step-{progress.step:08d}"
    with atomic_directory(state_dir / name) as tmp:
        save_file({k: v.contiguous() for k, v in model.state_dict().items()}, str(tmp / WEIGHTS_NAME))
        torch.save({"optimizer": optimizer.state_dict(), "scheduler": scheduler.state_dict()}, tmp / "trainer.pt")
        atomic_write_json(tmp / "progress.json", asdict(progress))
    atomic_write_text(state_dir / LATEST, name + "\n")
    for old in state_dir.glob("step-*"):
        if old.name != name:
            shutil.rmtree(old, ignore_errors=True)
    return state_dir / name


def load_checkpoint(state_dir: Path, model: VisionModel, optimizer, scheduler) -> Progress | None:
    from safetensors.torch import load_file

    pointer = state_dir / LATEST
    if not pointer.is_file():
        return None
    d = state_dir / pointer.read_text().strip()
    model.load_state_dict(load_file(str(d / WEIGHTS_NAME)))
    state = torch.load(d / "trainer.pt", weights_only=False)
    optimizer.load_state_dict(state["optimizer"])
    scheduler.load_state_dict(state["scheduler"])
    return Progress(**json.loads((d / "progress.json").read_text()))


def read_progress(state_dir: Path) -> Progress | None:
    pointer = state_dir / LATEST
    if not pointer.is_file():
        return None
    return Progress(**json.loads((state_dir / pointer.read_text().strip() / "progress.json").read_text()))


def train_vision(cfg: DictConfig) -> dict[str, Any]:
    """Train (or resume) and write ``out_dir``; returns the metrics written to metrics.json."""
    tr = cfg.trainer
    if tr.num_threads > 0:
        torch.set_num_threads(int(tr.num_threads))
    device = str(tr.device)
    if device.startswith("cuda") and not torch.cuda.is_available():
        raise StageError(f"trainer.device={device} but no CUDA device is available; use trainer.device=cpu")
    try:
        index = load_index(cfg.data_dir)
        frames, classes = load_split(cfg.data_dir, "train", int(tr.max_train_frames))
    except VisionDatasetError as e:
        raise StageError(str(e)) from e
    if not frames:
        raise StageError(f"data_dir={cfg.data_dir} has no training frames")
    stems = [e["stem"] for e in index["frames"] if e["split"] == "train"][: len(frames)]
    config = build_config(cfg, classes)
    processor = MaskRCNNProcessor(classes, int(tr.min_pixels), Augment(**OmegaConf.to_container(tr.augment)))
    torch.manual_seed(int(cfg.seed))
    model = VisionModel(config).to(device)
    params = [p for p in model.parameters() if p.requires_grad]
    optimizer = torch.optim.AdamW(params, lr=float(tr.lr), weight_decay=float(tr.weight_decay))
    total, warmup = int(tr.steps), int(tr.warmup_steps)
    scheduler = torch.optim.lr_scheduler.LambdaLR(optimizer, lambda s: lr_factor(s, total, warmup))
    state_dir = Path(cfg.state_dir)
    fp = fingerprint(cfg, stems)
    claim_state_dir(state_dir, bool(cfg.resume), fp, read_progress)
    progress = load_checkpoint(state_dir, model, optimizer, scheduler)
    if progress is None:
        progress = Progress(fp)
        if cfg.get("init_from"):
            init_weights(model, Path(cfg.init_from), config)
    resumed_from = progress.step
    draw_p = None
    if float(tr.repeat_factor_threshold) > 0:
        weights = repeat_factors(frames, float(tr.repeat_factor_threshold))
        draw_p = weights / weights.sum()
    model.train()
    t0, window = time.perf_counter(), []
    run_start = t0  # max_minutes counts from the start of this run, not from the last checkpoint
    stop_after = int(tr.debug_stop_after_steps)
    bar = None
    if cfg.progress:
        from tqdm import tqdm

        bar = tqdm(total=total, initial=progress.step, desc="train vision", unit="step")
    stopped_early = False
    while progress.step < total:
        step = progress.step
        rng = np.random.default_rng([int(cfg.seed), step])
        torch.manual_seed(_hash_int(f"{cfg.seed}/{step}"))
        if draw_p is None:  # uniform: the same draws as before repeat-factor sampling existed
            picks = rng.integers(0, len(frames), int(tr.batch_size))
        else:
            picks = rng.choice(len(frames), size=int(tr.batch_size), p=draw_p)
        batch = [processor.sample(frames[i], rng) for i in picks]
        images = [b[0].to(device) for b in batch]
        targets = [{k: v.to(device) for k, v in b[1].items()} for b in batch]
        losses = model(images, targets)
        loss = sum(losses.values())
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(params, float(tr.grad_clip))
        optimizer.step()
        scheduler.step()
        window.append(float(loss.detach()))
        progress.step += 1
        if len(window) >= int(tr.log_every_steps) or progress.step == total:
            progress.losses.append(round(float(np.mean(window)), 5))
            window = []
        if bar is not None:
            bar.update(1)
            bar.set_postfix(loss=f"{float(loss):.3f}")
        out_of_time = tr.max_minutes > 0 and (time.perf_counter() - run_start) / 60 >= tr.max_minutes
        interrupted = stop_after > 0 and progress.step - resumed_from >= stop_after
        if progress.step % int(tr.checkpoint_every_steps) == 0 or out_of_time or interrupted:
            progress.seconds += time.perf_counter() - t0
            t0 = time.perf_counter()
            save_checkpoint(state_dir, model, optimizer, scheduler, progress)
        if out_of_time or interrupted:
            stopped_early = progress.step < total
            break
    if bar is not None:
        bar.close()
    progress.seconds += time.perf_counter() - t0
    save_checkpoint(state_dir, model, optimizer, scheduler, progress)
    metrics = {
        "steps": progress.step,
        "steps_planned": total,
        "finished": progress.step >= total,
        "resumed_from_step": resumed_from,
        "train_frames": len(frames),
        "classes": len(classes),
        "loss_curve": progress.losses,
        "final_loss": progress.losses[-1] if progress.losses else None,
        "train_seconds": round(progress.seconds, 1),
        "device": device,
        "stopped_early": stopped_early,
    }
    with atomic_directory(cfg.out_dir) as tmp:
        model.to("cpu").save_pretrained(tmp)
        atomic_write_json(tmp / "metrics.json", metrics)
    return metrics


def weights_id(weights_dir: str | Path) -> str:
    """A short content hash of a vision model's weights: the first 16 hex digits of the sha256 of
    ``model.safetensors`` (runs and reports name weights by it; a folder name says nothing across machines)."""
    from train.bundle import _sha256

    return _sha256(Path(weights_dir) / WEIGHTS_NAME)[:16]


def package_vision(model_dir: str | Path, out_dir: str | Path, dtype: str = "float32") -> Path:
    """Copy a trained vision checkpoint (weights, config with class list, metrics) to the runtime location.

    ``dtype="float16"`` stores the floating-point tensors at half precision (half the bytes: weights
    that are kept in a repository); ``VisionModel.from_pretrained`` loads them into float32 as always.
    """
    from safetensors.torch import load_file, save_file

    from train.bundle import MANIFEST, _sha256
    from train.vision.config import PACKAGE_DTYPES

    if dtype not in PACKAGE_DTYPES:
        raise ValueError(f"dtype={dtype!r}: use {' or '.join(PACKAGE_DTYPES)}")
    model_dir = Path(model_dir)
    if not (model_dir / WEIGHTS_NAME).is_file():
        raise FileNotFoundError(f"{model_dir} has no {WEIGHTS_NAME}; give a beast-train-vision out_dir")
    with atomic_directory(out_dir) as tmp:
        for name in ("config.json", "metrics.json"):
            if (model_dir / name).is_file():
                shutil.copy2(model_dir / name, tmp / name)
        if dtype == "float32":
            shutil.copy2(model_dir / WEIGHTS_NAME, tmp / WEIGHTS_NAME)
        else:
            state = load_file(str(model_dir / WEIGHTS_NAME))
            half = {k: v.half() if v.is_floating_point() else v for k, v in state.items()}
            save_file(half, str(tmp / WEIGHTS_NAME), metadata={"stored_dtype": dtype})
        files = sorted(p for p in tmp.iterdir() if p.is_file())
        atomic_write_json(
            tmp / MANIFEST,
            {"format": 1, "files": {p.name: {"sha256": _sha256(p), "bytes": p.stat().st_size} for p in files}},
        )
    return Path(out_dir)
