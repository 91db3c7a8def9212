"""Everything between a JSONL line and the model's tensors, and the cache of frozen-encoder outputs.

- :func:`load_examples` reads ``<split>.jsonl`` files (``{"instruction", "actions", "category"}``).
- :class:`PredictorProcessor` tokenises, encodes targets (pairs -> choice indices, EOS last)
  and collates batches.
- :class:`EncoderCache` stores the frozen encoder's last hidden layer per dataset file, keyed by
  the identity of the encoder weights, the tokenizer files, ``max_length`` and the texts, so
  that any change to one of them is a cache miss (never a stale hit).
"""

from __future__ import annotations

import hashlib
import json
import random
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import torch

from sim.files import atomic_directory, atomic_write_json
from sim.ontology import Ontology
from train.predictor.configuration_predictor import PredictorConfig
from train.predictor.modeling_predictor import BOS, IGNORE

CACHE_FORMAT = 1  # bump when the stored layout changes
WEIGHT_FILES = ("model.safetensors", "pytorch_model.bin")
TOKENIZER_FILES = ("tokenizer.json", "vocab.txt", "tokenizer_config.json", "special_tokens_map.json")


@dataclass(frozen=True)
class Example:
    instruction: str
    actions: tuple[tuple[str, str], ...]
    category: str = ""


def load_examples(path: str | Path, limit: int = 0, seed: int = 0) -> list[Example]:
    """Examples of one JSONL file; ``limit`` > 0 keeps a seeded random subset in file order."""
    rows = []
    with open(path) as f:
        for line in f:
            if line.strip():
                r = json.loads(line)
                rows.append(Example(r["instruction"], tuple((a, o) for a, o in r["actions"]), r.get("category", "")))
    if 0 < limit < len(rows):
        keep = sorted(random.Random(seed).sample(range(len(rows)), limit))  # files are grouped by category
        rows = [rows[i] for i in keep]
    return rows


def check_examples(examples: Iterable[Example], ontology: Ontology, max_steps: int, source: str) -> None:
    """Every gold pair must be legal (its probability is never zero) and fit in ``max_steps``."""
    for i, ex in enumerate(examples):
        problem = ontology.validate_sequence(list(ex.actions))
        if problem is None and not 1 <= len(ex.actions) <= max_steps:
            problem = f"{len(ex.actions)} steps; the model decodes 1 to {max_steps}"
        if problem is not None:
            raise ValueError(f"{source} line {i + 1} ({ex.instruction!r}): {problem}")


@dataclass
class PredictorBatch:
    """Model inputs (token ids or cached hidden states) and teacher-forcing targets."""

    attention_mask: torch.Tensor  # [B, S] 1 = token
    step_actions: torch.Tensor  # [B, T] BOS then the gold actions
    step_objects: torch.Tensor  # [B, T]
    targets: torch.Tensor  # [B, T] gold choice per step (pair index or EOS), IGNORE at padding
    input_ids: torch.Tensor | None = None  # [B, S]
    encoder_hidden_states: torch.Tensor | None = None  # [B, S, H]

    def encoder_inputs(self) -> dict[str, torch.Tensor | None]:
        return {
            "attention_mask": self.attention_mask,
            "input_ids": self.input_ids,
            "encoder_hidden_states": self.encoder_hidden_states,
        }


# -- the cache of frozen-encoder outputs ----------------------------------------------------
def _sha256_file(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def encoder_identity(encoder_path: str | Path, tokenizer_path: str | Path, max_length: int) -> str:
    """A key that changes when the weights, the encoder config, the tokenizer or max_length do.

    Weights are identified by path, size and mtime (hashing 90 MB per run would cost a second);
    config and tokenizer files are small and hashed.
    """
    enc, tok = Path(encoder_path).resolve(), Path(tokenizer_path).resolve()
    parts: dict[str, object] = {"format": CACHE_FORMAT, "max_length": int(max_length)}
    for name in WEIGHT_FILES:
        p = enc / name
        if p.exists():
            st = p.stat()
            parts[f"weights:{name}"] = [str(p.resolve()), st.st_size, st.st_mtime_ns]
    if (enc / "config.json").exists():
        parts["config.json"] = _sha256_file(enc / "config.json")
    for name in TOKENIZER_FILES:
        if (tok / name).exists():
            parts[f"tokenizer:{name}"] = _sha256_file(tok / name)
    if not any(k.startswith("weights:") for k in parts):
        raise FileNotFoundError(f"no encoder weights ({' or '.join(WEIGHT_FILES)}) in {enc}")
    return hashlib.sha256(json.dumps(parts, sort_keys=True).encode()).hexdigest()[:20]


class CachedEncodings:
    """Hidden states of a set of texts: one flat fp16 tensor plus offsets (no padding stored)."""

    def __init__(self, texts: list[str], hidden: torch.Tensor, offsets: torch.Tensor):
        self.texts, self.hidden, self.offsets = texts, hidden, offsets  # [N_tokens, H], [N + 1]
        self.index = {t: i for i, t in enumerate(texts)}

    def __contains__(self, text: str) -> bool:
        return text in self.index

    def get(self, text: str) -> torch.Tensor:
        i = self.index[text]
        return self.hidden[self.offsets[i] : self.offsets[i + 1]]  # [L, H], a view

    def merge(self, other: CachedEncodings) -> CachedEncodings:
        new = [t for t in other.texts if t not in self.index]
        if not new:
            return self
        parts = [other.get(t) for t in new]
        lengths = torch.tensor([len(p) for p in parts], dtype=torch.long)
        offsets = torch.cat([self.offsets, self.offsets[-1] + torch.cumsum(lengths, 0)])
        return CachedEncodings(self.texts + new, torch.cat([self.hidden, *parts]), offsets)


class EncoderCache:
    """On-disk cache: ``<cache_dir>/<encoder identity>/<name>-<texts hash>/{hidden.safetensors, meta.json}``."""

    def __init__(
        self,
        cache_dir: str | Path,
        encoder_path: str,
        tokenizer,
        max_length: int,
        batch_size: int = 64,
        progress: bool = False,
    ):
        self.cache_dir, self.encoder_path = Path(cache_dir), encoder_path
        self.tokenizer, self.max_length, self.batch_size, self.progress = tokenizer, max_length, batch_size, progress
        self.key = encoder_identity(encoder_path, tokenizer.name_or_path, max_length)
        self.hits = self.misses = 0
        self._bert: torch.nn.Module | None = None

    def shard_dir(self, texts: Sequence[str], name: str) -> Path:
        digest = hashlib.sha256("\n".join(texts).encode()).hexdigest()[:16]
        return self.cache_dir / self.key / f"{name}-{digest}"

    def load_or_encode(self, texts: Iterable[str], name: str) -> CachedEncodings:
        """The hidden states of the unique ``texts``, from disk if this exact shard exists."""
        from safetensors.torch import load_file

        unique = sorted(set(texts))
        shard = self.shard_dir(unique, name)
        if (shard / "meta.json").exists():
            meta = json.loads((shard / "meta.json").read_text())
            tensors = load_file(str(shard / "hidden.safetensors"))
            self.hits += 1
            return CachedEncodings(meta["texts"], tensors["hidden"], tensors["offsets"])
        self.misses += 1
        enc = self._encode(unique, name)
        self._write(shard, enc, name)
        return enc

    @torch.no_grad()
    def _encode(self, texts: list[str], name: str) -> CachedEncodings:
        from tqdm import tqdm
        from transformers import AutoModel

        if self._bert is None:
            self._bert = AutoModel.from_pretrained(self.encoder_path).eval()
        lengths = [len(ids) for ids in self.tokenizer(texts, truncation=True, max_length=self.max_length)["input_ids"]]
        order = sorted(range(len(texts)), key=lambda i: lengths[i])  # similar lengths together: little padding
        per_text: list[torch.Tensor | None] = [None] * len(texts)
        starts = range(0, len(order), self.batch_size)
        for start in tqdm(starts, desc=f"encode {name}", unit="batch", disable=not self.progress, leave=False):
            idx = order[start : start + self.batch_size]
            tok = self.tokenizer(
                [texts[i] for i in idx], truncation=True, max_length=self.max_length, padding=True, return_tensors="pt"
            )
            hidden = self._bert(**tok).last_hidden_state.to(torch.float16)  # [b, S, H]
            for row, i in enumerate(idx):
                per_text[i] = hidden[row, : lengths[i]].clone()  # truncated to the real length
        parts = [p for p in per_text if p is not None]
        offsets = torch.zeros(len(texts) + 1, dtype=torch.long)
        offsets[1:] = torch.cumsum(torch.tensor(lengths, dtype=torch.long), 0)
        hidden_dim = self._bert.config.hidden_size
        flat = torch.cat(parts) if parts else torch.zeros(0, hidden_dim, dtype=torch.float16)
        return CachedEncodings(texts, flat, offsets)

    def _write(self, shard: Path, enc: CachedEncodings, name: str) -> None:
        from safetensors.torch import save_file

        with atomic_directory(shard) as tmp:
            save_file({"hidden": enc.hidden.contiguous(), "offsets": enc.offsets}, str(tmp / "hidden.safetensors"))
            # meta.json last: its presence marks a complete shard
            atomic_write_json(
                tmp / "meta.json",
                {
                    "name": name,
                    "encoder": self.encoder_path,
                    "key": self.key,
                    "max_length": self.max_length,
                    "texts": enc.texts,
                },
            )


# -- the processor ---------------------------------------------------------------------------
class PredictorProcessor:
    def __init__(self, config: PredictorConfig, tokenizer=None):
        self.config = config
        if tokenizer is None:
            from transformers import AutoTokenizer

            tokenizer = AutoTokenizer.from_pretrained(config.resolved_encoder_path())
        self.tokenizer = tokenizer
        self.action_index = {a: i for i, a in enumerate(config.actions)}
        self.object_index = {o: i for i, o in enumerate(config.objects)}
        self.n_objects = len(config.objects)
        self.eos_index = len(config.actions) * self.n_objects

    def encoder_cache(self, cache_dir: str | Path, progress: bool = False) -> EncoderCache:
        return EncoderCache(
            cache_dir,
            self.config.resolved_encoder_path(),
            self.tokenizer,
            self.config.encoder_max_length,
            progress=progress,
        )

    def tokenize(self, texts: Sequence[str]) -> dict[str, torch.Tensor]:
        tok = self.tokenizer(
            list(texts), truncation=True, max_length=self.config.encoder_max_length, padding=True, return_tensors="pt"
        )
        return {"input_ids": tok["input_ids"], "attention_mask": tok["attention_mask"]}

    def encode_target(self, actions: Sequence[tuple[str, str]]) -> tuple[list[int], list[int], list[int]]:
        """Pairs -> (step actions, step objects, targets): inputs are BOS + pairs, targets pairs + EOS."""
        a = [self.action_index[x] for x, _ in actions]
        o = [self.object_index[y] for _, y in actions]
        targets = [ai * self.n_objects + oi for ai, oi in zip(a, o, strict=True)] + [self.eos_index]
        return [BOS, *a], [BOS, *o], targets

    def encoder_inputs(self, texts: Sequence[str], cache: CachedEncodings | None = None) -> dict[str, torch.Tensor]:
        """``attention_mask`` plus ``input_ids`` (no cache) or padded ``encoder_hidden_states``."""
        if cache is None:
            return self.tokenize(texts)
        states = [cache.get(t) for t in texts]  # each [L_i, H]
        S = max(len(s) for s in states)
        hidden = torch.zeros(len(states), S, states[0].shape[-1], dtype=states[0].dtype)  # [B, S, H]
        mask = torch.zeros(len(states), S, dtype=torch.long)
        for i, s in enumerate(states):
            hidden[i, : len(s)] = s
            mask[i, : len(s)] = 1
        return {"attention_mask": mask, "encoder_hidden_states": hidden}

    def collate(self, examples: Sequence[Example], cache: CachedEncodings | None = None) -> PredictorBatch:
        enc = self.encoder_inputs([ex.instruction for ex in examples], cache)
        encoded = [self.encode_target(ex.actions) for ex in examples]
        T = max(len(t) for _, _, t in encoded)
        step_a = torch.zeros(len(examples), T, dtype=torch.long)  # padding inputs are never attended to
        step_o = torch.zeros(len(examples), T, dtype=torch.long)
        targets = torch.full((len(examples), T), IGNORE, dtype=torch.long)
        for i, (a, o, t) in enumerate(encoded):
            step_a[i, : len(a)], step_o[i, : len(o)], targets[i, : len(t)] = (
                torch.tensor(a),
                torch.tensor(o),
                torch.tensor(t),
            )
        return PredictorBatch(
            enc["attention_mask"], step_a, step_o, targets, enc.get("input_ids"), enc.get("encoder_hidden_states")
        )

    def batches(
        self, examples: Sequence[Example], batch_size: int, cache: CachedEncodings | None = None
    ) -> Iterator[PredictorBatch]:
        for start in range(0, len(examples), batch_size):
            yield self.collate(examples[start : start + batch_size], cache)
