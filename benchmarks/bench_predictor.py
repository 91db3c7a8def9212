"""Speed of the action predictor on this CPU.

    python benchmarks/bench_predictor.py --bundle artifacts/runtime --data artifacts/data [--threads 2]

- ``parse`` latency for one instruction (tokenise + encoder forward + greedy decode), p50/p95
  over ``--n`` instructions of the complex split, as `beast parse` does it after start-up;
- batch throughput (instructions per second) at batch 256, encoder included;
- training throughput (examples per second, forward + backward + Adam step) with the frozen
  encoder's outputs cached vs. running the encoder in every step.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
os.environ.setdefault("HF_HUB_OFFLINE", "1")
os.environ.setdefault("TOKENIZERS_PARALLELISM", "false")

import torch  # noqa: E402

from train.bundle import load_bundle  # noqa: E402
from train.predictor.evaluation import predict  # noqa: E402
from train.predictor.modeling_predictor import ActionPredictor  # noqa: E402
from train.predictor.processor_predictor import load_examples  # noqa: E402


def percentile(xs: list[float], q: float) -> float:
    xs = sorted(xs)
    return xs[min(len(xs) - 1, int(round(q * (len(xs) - 1))))]


def train_throughput(bundle, examples, cached: bool, steps: int, batch_size: int) -> float:
    cfg = bundle.model.config
    model = ActionPredictor(cfg, bundle.ontology.affordance_mask(), load_encoder=not cached)
    if not cached:
        model.bert = bundle.model.bert  # the same frozen encoder, run in every step
    model.train()
    opt = torch.optim.Adam([p for p in model.parameters() if p.requires_grad], lr=1e-4)
    proc = bundle.processor
    feats = (
        proc.encoder_cache(ROOT / "artifacts" / "cache" / "encoder").load_or_encode(
            [e.instruction for e in examples], "bench"
        )
        if cached
        else None
    )
    batches = list(proc.batches(examples[: steps * batch_size], batch_size, feats))
    t0 = time.perf_counter()
    for b in batches:
        loss = model.loss(
            model(step_actions=b.step_actions, step_objects=b.step_objects, **b.encoder_inputs()), b.targets
        )
        opt.zero_grad()
        loss.backward()
        opt.step()
    return len(batches) * batch_size / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bundle", default="artifacts/runtime")
    ap.add_argument("--data", default="artifacts/data")
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--train-steps", type=int, default=30)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    bundle = load_bundle(args.bundle)
    examples = load_examples(Path(args.data) / "complex.jsonl", limit=max(args.n, 256 * 4, 64 * args.train_steps))
    texts = [e.instruction for e in examples]
    for t in texts[:20]:  # warm-up
        predict(bundle.model, bundle.processor, [t])
    lat = []
    for t in texts[: args.n]:
        t0 = time.perf_counter()
        predict(bundle.model, bundle.processor, [t])
        lat.append(1000 * (time.perf_counter() - t0))
    t0 = time.perf_counter()
    predict(bundle.model, bundle.processor, texts[:1024], batch_size=256)
    throughput = 1024 / (time.perf_counter() - t0)
    cached = train_throughput(bundle, examples, True, args.train_steps, 64)
    live = train_throughput(bundle, examples, False, args.train_steps, 64)
    rows = {
        "parse latency p50 (ms)": f"{statistics.median(lat):.1f}",
        "parse latency p95 (ms)": f"{percentile(lat, 0.95):.1f}",
        "batch throughput (instructions/s, batch 256)": f"{throughput:.0f}",
        "training throughput, cached encoder (examples/s)": f"{cached:.0f}",
        "training throughput, encoder in the loop (examples/s)": f"{live:.0f}",
    }
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, torch threads {args.threads}")
    print("| measure | value |\n|---|---|")
    for k, v in rows.items():
        print(f"| {k} | {v} |")
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
