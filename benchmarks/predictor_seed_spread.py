"""How far the CI-scale predictor metrics move from one training run to the next.

The regression gate (``.ci/run``: ``beast-report report_scale=ci gate=true``) compares one
CI-scale training run with ``eval/reference/ci.json``. A change of CPU (another float order in
the kernels) gives a different, equally valid training run, so each tolerance in
``conf/report/tolerances.yaml`` has to cover the spread of that run-to-run noise. This script
measures it with other seeds (data sampling, training order and init all change with
``scale.seed``):

    python benchmarks/predictor_seed_spread.py run --seeds 1 2 3 4 --out /tmp/spread
    python benchmarks/predictor_seed_spread.py table /tmp/spread/seed_* [--reference eval/reference/ci.json]

``run`` calls ``beast-report report_scale=ci stages=[predictor] scale.seed=K`` per seed (about
3.5 min each on 2 cores) and leaves ``OUT/seed_K/metrics.json``. ``table`` prints, for every
``predictor.*.paired_acc`` metric, the reference, each run, min, max, standard deviation, the
largest drop below the reference, a suggested tolerance (that drop plus one standard deviation,
rounded up to 0.01) and the tolerance the gate uses, and marks the metrics whose largest observed
drop the tolerance does not cover. Other seeds also draw other evaluation subsets, so the spread
is an upper bound on what a change of CPU alone does.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from eval.regression_gate import Tolerances  # noqa: E402


def _metrics(path: Path) -> dict[str, float]:
    f = path / "metrics.json" if path.is_dir() else path
    if not f.is_file():
        raise SystemExit(f"error: {f} does not exist (give a beast-report out dir or its metrics.json)")
    data = json.loads(f.read_text())
    return data.get("metrics", data)


def run(args: argparse.Namespace) -> None:
    out = Path(args.out)
    env = dict(
        os.environ,
        MUJOCO_GL="egl",
        PYOPENGL_PLATFORM="egl",
        HF_HUB_OFFLINE="1",
        TRANSFORMERS_OFFLINE="1",
        HF_DATASETS_OFFLINE="1",
        TOKENIZERS_PARALLELISM="false",
    )
    report = Path(sys.executable).with_name("beast-report")
    for seed in args.seeds:
        dest = out / f"seed_{seed}"
        if (dest / "metrics.json").is_file():
            print(f"seed {seed}: {dest} exists, kept")
            continue
        env["BEAST_ARTIFACTS"] = str(out / f"work_{seed}")
        cmd = [
            str(report),
            "report_scale=ci",
            "stages=[predictor]",
            f"scale.seed={seed}",
            f"out={dest}",
            "print_summary=false",
        ]
        print("==", " ".join(cmd), flush=True)
        rc = subprocess.call(cmd, env=env, cwd=ROOT)
        if rc != 0:
            raise SystemExit(f"error: beast-report for seed {seed} exited {rc}")


def table(args: argparse.Namespace) -> None:
    reference = _metrics(Path(args.reference))
    tol = Tolerances.load(args.tolerances)
    runs = {Path(p).name: _metrics(Path(p)) for p in args.dirs}
    keys = [k for k in sorted(reference) if k.startswith("predictor.") and k.endswith(args.suffix)]
    print(
        f"| metric | reference | {' | '.join(runs)} | min | max | sd | largest drop | suggested | tolerance | covered |"
    )
    print("|---|---:|" + "---:|" * len(runs) + "---:|---:|---:|---:|---:|---:|---|")
    for k in keys:
        vals = [r[k] for r in runs.values() if k in r]
        if len(vals) < 2:
            continue
        worst = max(0.0, reference[k] - min(vals))
        t = tol.tolerance(k)
        sd = statistics.stdev(vals)
        suggested = math.ceil(round((worst + sd) * 100, 6)) / 100
        row = " | ".join(f"{v:.3f}" for v in vals)
        print(
            f"| {k} | {reference[k]:.3f} | {row} | {min(vals):.3f} | {max(vals):.3f} | "
            f"{sd:.3f} | {worst:.3f} | {suggested:.2f} | {t:.2f} | {'yes' if worst <= t else '**no**'} |"
        )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="one CI-scale predictor report per seed")
    r.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3, 4])
    r.add_argument("--out", required=True)
    t = sub.add_parser("table", help="the spread of finished runs beside the reference and the tolerances")
    t.add_argument("dirs", nargs="+", help="beast-report out dirs (or metrics.json files)")
    t.add_argument("--reference", default=str(ROOT / "eval/reference/ci.json"))
    t.add_argument("--tolerances", default=str(ROOT / "conf/report/tolerances.yaml"))
    t.add_argument("--suffix", default="paired_acc", help="which metrics (name ending); '' for all")
    args = p.parse_args()
    run(args) if args.cmd == "run" else table(args)


if __name__ == "__main__":
    main()
