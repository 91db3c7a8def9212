"""The RoboEXP metrics inside ``beast-eval``: the seeded exploration suites, explorer beside baselines.

    beast-eval predictor=false explore.enabled=true                       oracle vision, every suite
    beast-eval predictor=false explore.enabled=true explore.size=1 explore.suites=[doors]
    beast-eval explore.enabled=true explore.backend=maskrcnn              the trained Mask R-CNN

Writes ``exploration.json`` (per suite and method the summary, and every scene's row),
``exploration.md`` and ``exploration.png`` into the stage's output directory.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

from sim.stage import CONF_DIR, StageError

METHODS = ("commonsense", "naive", "llm")

SUMMARY_BARS = (("success", "success"), ("object_recovery", "object recovery"), ("state_recovery", "state recovery"))


def validate_explore(x: Any) -> None:
    """Check the ``explore`` block of conf/eval.yaml before anything runs."""
    import yaml  # not runtime.explore: that imports robosuite, whose import-time warnings would cloud the error

    known = list(yaml.safe_load((CONF_DIR / "explore" / "default.yaml").read_text())["suites"]["names"])
    bad = [s for s in x.suites if s not in known]
    if bad:
        raise StageError(f"explore.suites names unknown suites {bad}; use some of {known}")
    bad = [m for m in x.methods if m not in METHODS]
    if bad:
        raise StageError(f"explore.methods names unknown methods {bad}; use some of {list(METHODS)}")
    if "llm" in x.methods and not x.llm_url:
        raise StageError("explore.methods has llm but explore.llm_url is empty; give an OpenAI-compatible URL")
    if x.size < 1:
        raise StageError(f"explore.size={x.size}: must be at least 1 scene per suite")
    if x.backend not in ("oracle", "maskrcnn"):
        raise StageError(f"explore.backend={x.backend}: use oracle or maskrcnn")
    if x.backend == "maskrcnn" and not (Path(x.vision_dir) / "model.safetensors").is_file():
        raise StageError(
            f"explore.backend=maskrcnn needs trained weights, but {x.vision_dir}/model.safetensors is missing; "
            "run beast-train-vision or set explore.vision_dir"
        )


def evaluate_exploration(x: Any, progress: bool = True) -> dict[str, Any]:
    """Run the suites of ``x`` (the ``explore`` config block); the result of runtime.explore.metrics.evaluate."""
    import torch  # noqa: F401  (before MuJoCo renders with EGL: the other order segfaults)
    from tqdm.auto import tqdm

    from runtime.explore.explorer import load_explore_config
    from runtime.explore.metrics import evaluate
    from sim.world import World

    logging.getLogger("robosuite_logs").disabled = True
    overrides: dict[str, Any] = {"vision": {"backend": x.backend, "checkpoint_dir": str(x.vision_dir)}}
    if x.llm_url:
        overrides["decision"] = {"llm": {"url": str(x.llm_url)}}
    cfg = load_explore_config(overrides=overrides)
    suites, methods = list(x.suites), tuple(x.methods)
    bar = tqdm(total=len(suites) * len(methods) * int(x.size), desc="exploration", unit="scene", disable=not progress)

    def tick(message: str) -> None:
        bar.set_postfix_str(message[:60])
        bar.update(1)

    world = World(int(x.seed))
    try:
        result = evaluate(world, suites, int(x.size), int(x.seed), methods, cfg, tick)
    finally:
        bar.close()
    return result


def plot_exploration(result: dict[str, Any], path: Path, title: str) -> Path:
    """One panel per summary measure: suites on x, a bar per method."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    suites = [s for s in result if s != "scenes"]
    methods = sorted({m for s in suites for m in result[s]}, key=lambda m: (m != "commonsense", m))
    fig, axes = plt.subplots(1, len(SUMMARY_BARS), figsize=(4 * len(SUMMARY_BARS), 3.6), sharey=True)
    x = np.arange(len(suites))
    w = 0.8 / max(len(methods), 1)
    for ax, (key, label) in zip(axes, SUMMARY_BARS, strict=True):
        for i, m in enumerate(methods):
            vals = [result[s].get(m, {}).get(key, np.nan) for s in suites]
            ax.bar(x + i * w - 0.4 + w / 2, vals, w, label=m)
        ax.set_xticks(x, [s.replace("_", " ") for s in suites], rotation=30, ha="right", fontsize=8)
        ax.set_ylim(0, 1.05)
        ax.set_title(label)
    axes[0].legend(fontsize=8, loc="lower left")
    fig.suptitle(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def render_exploration(result: dict[str, Any], x: Any, figure: str) -> str:
    from runtime.explore.metrics import markdown_tables

    return "\n".join(
        [
            f"# RoboEXP exploration, {x.backend} vision",
            "",
            f"{x.size} seeded scenes per suite from seed {x.seed}; methods {', '.join(x.methods)}. Success: the "
            "final ACSG equals the ground truth; object recovery: hidden objects found; state recovery: fixtures "
            "and objects back as they were; unexplored: closed space never looked into; GED: graph edit distance "
            "to the ground-truth ACSG; actions/minimum: interactions over the fewest needed.",
            "",
            f"![exploration per suite]({figure})",
            "",
            markdown_tables(result),
        ]
    )
