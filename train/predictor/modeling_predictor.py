"""The BEAST action predictor (paper Section 3.4), in one file that reads top to bottom.

    instruction --BERT (frozen, last hidden layer)--> [B, S, 384] --Linear--> [B, S, d]
      --TransformerEncoder (2 layers, 2 heads)--> memory [B, S, d]
    previous pairs (BOS, (a1, o1), ...) as one-hot [B, T, nA + nO + 1] --Linear + position--> [B, T, d]
      --TransformerDecoder (causal, attends to memory)--> h [B, T, d]
    head: action logits [B, T, nA], object logits [B, T, nO], EOS logit [B, T, 1]
      p(pair a, o) = (1 - sigmoid(eos)) * softmax_a[a] * softmax_o[o] * mask[a, o] / Z
      p(EOS)       = sigmoid(eos)
    where Z renormalises the masked outer product over all legal pairs, so impossible pairs
    get exactly zero probability and the pairs plus EOS sum to one.

The output space of one step is flattened to ``nA * nO + 1`` choices: pair (a, o) has index
``a * nO + o`` and EOS is the last index. Decoding feeds back the chosen pair as a one-hot
vector (never the distribution), as the paper does. The confidence of a decoded sequence is
the PRODUCT of its step probabilities, the EOS step included (beam search ranks by the same
number). A parse has at least one pair (EOS cannot be the first choice). A parse whose
confidence is below ``config.confidence_threshold`` becomes ``[("unsure", "none")]``.

The encoder can run inside the model (token ids) or be skipped when its outputs were
precomputed (``encoder_hidden_states``, see processor_predictor.EncoderCache).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from sim.files import atomic_directory
from train.predictor.configuration_predictor import PredictorConfig

BOS = -1  # step-input index meaning "no previous pair yet"
IGNORE = -100  # target index of padded steps
WEIGHTS_NAME = "model.safetensors"
UNSURE = ("unsure", "none")


@dataclass
class Parse:
    """One decoded instruction."""

    actions: list[tuple[str, str]]
    confidence: float  # product of the step probabilities, EOS included, in [0, 1]


class ActionPredictor(nn.Module):
    def __init__(
        self,
        config: PredictorConfig,
        affordance_mask: np.ndarray | torch.Tensor | None = None,
        load_encoder: bool = True,
    ):
        super().__init__()
        self.config = config
        self.n_actions, self.n_objects = len(config.actions), len(config.objects)
        if not (self.n_actions and self.n_objects):
            raise ValueError("PredictorConfig.actions and .objects must be filled (from the ontology)")
        nA, nO, d = self.n_actions, self.n_objects, config.d_model

        # pretrained sentence encoder; None when only cached hidden states will be given
        self.bert: nn.Module | None = None
        if load_encoder:
            from transformers import AutoModel

            self.bert = AutoModel.from_pretrained(config.resolved_encoder_path())
            if config.freeze_encoder:
                self.bert.requires_grad_(False)
                self.bert.eval()

        self.enc_proj = nn.Linear(config.encoder_hidden_size, d)
        enc_layer = nn.TransformerEncoderLayer(
            d, config.n_heads, config.dim_feedforward, config.dropout, batch_first=True
        )
        self.encoder = nn.TransformerEncoder(enc_layer, config.n_encoder_layers, enable_nested_tensor=False)

        self.step_in = nn.Linear(nA + nO + 1, d)  # one-hot action + one-hot object + BOS flag
        self.step_pos = nn.Embedding(config.max_steps + 1, d)  # BOS + up to max_steps pairs
        dec_layer = nn.TransformerDecoderLayer(
            d, config.n_heads, config.dim_feedforward, config.dropout, batch_first=True
        )
        self.decoder = nn.TransformerDecoder(dec_layer, config.n_decoder_layers)

        self.action_head = nn.Linear(d, nA)
        self.object_head = nn.Linear(d, nO)
        self.eos_head = nn.Linear(d, 1)

        mask = torch.zeros(nA, nO) if affordance_mask is None else torch.as_tensor(affordance_mask, dtype=torch.float32)
        if mask.shape != (nA, nO):
            raise ValueError(f"affordance mask has shape {tuple(mask.shape)}, expected {(nA, nO)}")
        self.register_buffer("affordance_mask", mask)  # [nA, nO], 1 = legal pair

    # -- sizes --------------------------------------------------------------------------------
    @property
    def eos_index(self) -> int:
        return self.n_actions * self.n_objects

    @property
    def n_choices(self) -> int:
        return self.eos_index + 1

    def train(self, mode: bool = True) -> ActionPredictor:
        super().train(mode)
        if self.bert is not None and self.config.freeze_encoder:
            self.bert.eval()  # a frozen encoder never uses dropout
        return self

    # -- encoder --------------------------------------------------------------------------------
    def encode(
        self,
        attention_mask: torch.Tensor,
        input_ids: torch.Tensor | None = None,
        encoder_hidden_states: torch.Tensor | None = None,
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """Memory ``[B, S, d]`` and its padding mask ``[B, S]`` (True at padding)."""
        if encoder_hidden_states is None:
            if self.bert is None or input_ids is None:
                raise ValueError("give input_ids (with an encoder loaded) or encoder_hidden_states")
            grad = torch.is_grad_enabled() and not self.config.freeze_encoder
            with torch.set_grad_enabled(grad):
                hidden = self.bert(input_ids=input_ids, attention_mask=attention_mask).last_hidden_state
        else:
            hidden = encoder_hidden_states.to(self.enc_proj.weight.dtype)  # [B, S, H] (cache is fp16)
        padding = attention_mask == 0  # [B, S]
        x = self.enc_proj(hidden)  # [B, S, H] -> [B, S, d]
        memory = self.encoder(x, src_key_padding_mask=padding)  # [B, S, d]
        return memory, padding

    # -- decoder --------------------------------------------------------------------------------
    def embed_steps(self, step_actions: torch.Tensor, step_objects: torch.Tensor) -> torch.Tensor:
        """Previous pairs ``[B, T]`` (BOS = -1) -> one-hot ``[B, T, nA + nO + 1]`` -> ``[B, T, d]``."""
        bos = step_actions < 0  # [B, T]
        keep = (~bos).unsqueeze(-1)
        a = F.one_hot(step_actions.clamp(min=0), self.n_actions) * keep  # [B, T, nA]
        o = F.one_hot(step_objects.clamp(min=0), self.n_objects) * keep  # [B, T, nO]
        x = torch.cat([a, o, bos.unsqueeze(-1)], dim=-1).to(self.step_in.weight.dtype)  # [B, T, nA + nO + 1]
        positions = torch.arange(step_actions.shape[1], device=step_actions.device)
        return self.step_in(x) + self.step_pos(positions)  # [B, T, d]

    def head(self, h: torch.Tensor) -> torch.Tensor:
        """Decoder states ``[B, T, d]`` -> log-probabilities ``[B, T, nA * nO + 1]`` (EOS last).

        Computed in log space: log of (softmax_a outer softmax_o, masked, renormalised) equals
        a log-softmax of ``action_logit + object_logit`` over the legal pairs. Illegal pairs
        are -inf, so their probability is exactly zero; no epsilon is needed.
        """
        log_a = F.log_softmax(self.action_head(h), dim=-1)  # [B, T, nA]
        log_o = F.log_softmax(self.object_head(h), dim=-1)  # [B, T, nO]
        joint = log_a.unsqueeze(-1) + log_o.unsqueeze(-2)  # [B, T, nA, nO]
        joint = joint.masked_fill(self.affordance_mask == 0, float("-inf"))
        joint = joint - torch.logsumexp(joint, dim=(-2, -1), keepdim=True)  # renormalise over legal pairs
        eos = self.eos_head(h)  # [B, T, 1]
        pairs = F.logsigmoid(-eos).unsqueeze(-1) + joint  # log((1 - p_eos) * p(pair))
        return torch.cat([pairs.flatten(-2), F.logsigmoid(eos)], dim=-1)  # [B, T, nA * nO + 1]

    def decode_steps(
        self, memory: torch.Tensor, memory_padding: torch.Tensor, step_actions: torch.Tensor, step_objects: torch.Tensor
    ) -> torch.Tensor:
        """Log-probabilities of the next choice after each prefix: ``[B, T, nA * nO + 1]``."""
        T = step_actions.shape[1]
        causal = torch.triu(torch.ones(T, T, dtype=torch.bool, device=step_actions.device), diagonal=1)
        tgt = self.embed_steps(step_actions, step_objects)  # [B, T, d]
        h = self.decoder(tgt, memory, tgt_mask=causal, memory_key_padding_mask=memory_padding)  # [B, T, d]
        return self.head(h)

    def forward(
        self,
        attention_mask: torch.Tensor,
        step_actions: torch.Tensor,
        step_objects: torch.Tensor,
        input_ids: torch.Tensor | None = None,
        encoder_hidden_states: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """Teacher-forced log-probabilities ``[B, T, nA * nO + 1]``."""
        memory, padding = self.encode(attention_mask, input_ids, encoder_hidden_states)
        return self.decode_steps(memory, padding, step_actions, step_objects)

    @staticmethod
    def loss(log_probs: torch.Tensor, targets: torch.Tensor) -> torch.Tensor:
        """Mean over real steps of -log p(gold choice); ``targets`` ``[B, T]`` with IGNORE padding."""
        return F.nll_loss(log_probs.flatten(0, 1), targets.flatten(), ignore_index=IGNORE)

    # -- decoding ---------------------------------------------------------------------------------
    def _pair(self, choice: int) -> tuple[str, str]:
        a, o = divmod(choice, self.n_objects)
        return self.config.actions[a], self.config.objects[o]

    def _finish(self, choices: list[int], log_prob: float, threshold: float | None) -> Parse:
        confidence = float(np.exp(log_prob))
        threshold = self.config.confidence_threshold if threshold is None else threshold
        if confidence < threshold and UNSURE[0] in self.config.actions and UNSURE[1] in self.config.objects:
            return Parse([UNSURE], confidence)
        return Parse([self._pair(c) for c in choices], confidence)

    @torch.no_grad()
    def greedy_decode(
        self,
        attention_mask: torch.Tensor,
        input_ids: torch.Tensor | None = None,
        encoder_hidden_states: torch.Tensor | None = None,
        threshold: float | None = None,
    ) -> list[Parse]:
        """The paper's decoding: take the most probable choice, feed it back, stop at EOS.

        ``threshold`` overrides ``config.confidence_threshold`` (0 returns the raw decode).
        """
        memory, padding = self.encode(attention_mask, input_ids, encoder_hidden_states)
        B, device = memory.shape[0], memory.device
        step_a = torch.full((B, 1), BOS, dtype=torch.long, device=device)  # [B, t + 1]
        step_o = torch.full((B, 1), BOS, dtype=torch.long, device=device)
        log_prob = torch.zeros(B, dtype=torch.float64)
        done = torch.zeros(B, dtype=torch.bool)
        choices: list[list[int]] = [[] for _ in range(B)]
        for t in range(self.config.max_steps + 1):
            lp = self.decode_steps(memory, padding, step_a, step_o)[:, -1].cpu()  # [B, nA * nO + 1]
            if t == self.config.max_steps:  # no room for another pair: the sequence must end
                choice = torch.full((B,), self.eos_index, dtype=torch.long)
            else:
                if t == 0:  # a parse has at least one pair (its step probability keeps the EOS mass out)
                    lp[:, self.eos_index] = float("-inf")
                choice = lp.argmax(dim=-1)  # [B]
            step_lp = lp.gather(1, choice[:, None]).squeeze(1).double()
            log_prob += torch.where(done, torch.zeros_like(step_lp), step_lp)
            for b in torch.nonzero(~done & (choice != self.eos_index)).flatten().tolist():
                choices[b].append(int(choice[b]))
            done |= choice == self.eos_index
            if bool(done.all()):
                break
            nxt = torch.where(choice == self.eos_index, 0, choice).to(device)  # finished rows: any legal input
            step_a = torch.cat([step_a, (nxt // self.n_objects)[:, None]], dim=1)
            step_o = torch.cat([step_o, (nxt % self.n_objects)[:, None]], dim=1)
        return [self._finish(choices[b], float(log_prob[b]), threshold) for b in range(B)]

    @torch.no_grad()
    def beam_search(
        self,
        beam_size: int,
        attention_mask: torch.Tensor,
        input_ids: torch.Tensor | None = None,
        encoder_hidden_states: torch.Tensor | None = None,
        threshold: float | None = None,
    ) -> list[Parse]:
        """Beam search over whole sequences, ranked by their product of step probabilities.

        No length normalisation: the score is the same confidence that greedy decoding reports.
        Stops once the best finished sequence beats every live one (scores only fall).
        """
        memory, padding = self.encode(attention_mask, input_ids, encoder_hidden_states)
        out = []
        for b in range(memory.shape[0]):
            mem, pad = memory[b : b + 1], padding[b : b + 1]  # [1, S, d], [1, S]
            live: list[tuple[float, list[int]]] = [(0.0, [])]
            finished: list[tuple[float, list[int]]] = []
            for t in range(self.config.max_steps + 1):
                k = len(live)
                step_a = torch.tensor([[BOS] + [c // self.n_objects for c in seq] for _, seq in live])  # [k, t + 1]
                step_o = torch.tensor([[BOS] + [c % self.n_objects for c in seq] for _, seq in live])
                lp = (
                    self.decode_steps(
                        mem.expand(k, -1, -1), pad.expand(k, -1), step_a.to(mem.device), step_o.to(mem.device)
                    )[:, -1]
                    .double()
                    .cpu()
                )  # [k, V]
                if t == 0:  # at least one pair, as in greedy_decode
                    lp[:, self.eos_index] = float("-inf")
                if t == self.config.max_steps:  # no room for another pair
                    only_eos = torch.full_like(lp, float("-inf"))
                    only_eos[:, self.eos_index] = lp[:, self.eos_index]
                    lp = only_eos
                total = torch.tensor([s for s, _ in live], dtype=torch.float64)[:, None] + lp  # [k, V]
                scores, flat = total.flatten().topk(min(2 * beam_size, total.numel()))
                live_next: list[tuple[float, list[int]]] = []
                for score, index in zip(scores.tolist(), flat.tolist(), strict=True):
                    if score == float("-inf"):
                        break
                    row, choice = divmod(index, self.n_choices)
                    if choice == self.eos_index:
                        finished.append((score, live[row][1]))
                    elif len(live_next) < beam_size:
                        live_next.append((score, [*live[row][1], choice]))
                live = live_next
                best_finished = max((s for s, _ in finished), default=float("-inf"))
                if not live or best_finished >= live[0][0]:
                    break
            score, seq = max(finished, key=lambda f: f[0])
            out.append(self._finish(seq, score, threshold))
        return out

    # -- weights ----------------------------------------------------------------------------------
    def trainable_state_dict(self) -> dict[str, torch.Tensor]:
        """Everything but a frozen encoder (which is reloaded from ``encoder_path``)."""
        skip_bert = self.config.freeze_encoder
        return {
            k: v.detach().contiguous()
            for k, v in self.state_dict().items()
            if not (skip_bert and k.startswith("bert."))
        }

    def load_trainable_state_dict(self, state: dict[str, torch.Tensor]) -> None:
        missing, unexpected = self.load_state_dict(state, strict=False)
        missing = [k for k in missing if not (self.config.freeze_encoder and k.startswith("bert."))]
        if missing or unexpected:
            raise ValueError(f"weights do not fit the model: missing {missing[:5]}, unexpected {unexpected[:5]}")

    def save_pretrained(self, directory: str | Path) -> Path:
        """Write ``config.json`` and ``model.safetensors`` as one directory, atomically."""
        from safetensors.torch import save_file

        with atomic_directory(directory) as tmp:
            save_file(self.trainable_state_dict(), str(tmp / WEIGHTS_NAME))
            self.config.save(tmp)
        return Path(directory)

    @classmethod
    def from_pretrained(cls, directory: str | Path, load_encoder: bool = True) -> ActionPredictor:
        from safetensors.torch import load_file

        config = PredictorConfig.load(directory)
        model = cls(config, load_encoder=load_encoder)
        model.load_trainable_state_dict(load_file(str(Path(directory) / WEIGHTS_NAME)))
        return model.eval()
