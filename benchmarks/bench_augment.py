"""Wall time of generating every augmented split at the default (paper) scale.

    python benchmarks/bench_augment.py [--repeats 3] [--seed 0]

Composes the real ``beast-augment`` config, then times generation alone and generation plus
writing (DatasetDict + JSONL + summary) into a temporary directory. Prints a table.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from hydra import compose, initialize_config_dir  # noqa: E402
from omegaconf import OmegaConf  # noqa: E402

import augment.config  # noqa: E402,F401
from augment.cli import augment  # noqa: E402
from augment.generate import generate_splits  # noqa: E402
from augment.grammar import load_templates  # noqa: E402
from sim.ontology import load_ontology  # noqa: E402
from sim.stage import CONF_DIR  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    with initialize_config_dir(config_dir=str(CONF_DIR), version_base="1.3"):
        cfg = compose("augment", overrides=[f"seed={args.seed}", "progress=false"])
    onto = load_ontology(cfg.ontology_dir)
    templates = load_templates(cfg.templates)
    data_cfg = OmegaConf.to_container(cfg.data, resolve=True)
    gen, full, n = [], [], 0
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        data = generate_splits(onto, templates, data_cfg, seed=args.seed, progress=False)
        gen.append(time.perf_counter() - t0)
        n = sum(len(v) for v in data.splits.values())
        with tempfile.TemporaryDirectory() as tmp:
            cfg.out_dir = str(Path(tmp) / "data")
            t0 = time.perf_counter()
            augment(cfg)
            full.append(time.perf_counter() - t0)
    print()
    print(f"machine: {platform.processor() or platform.machine()}, {platform.python_version()}")
    print("| what | examples | median s | min s | examples/s |")
    print("|---|---|---|---|---|")
    for name, times in (("generate all splits", gen), ("generate + write (hf, jsonl, summary)", full)):
        med = statistics.median(times)
        print(f"| {name} | {n} | {med:.2f} | {min(times):.2f} | {n / med:,.0f} |")


if __name__ == "__main__":
    main()
