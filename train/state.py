"""Resumable training state shared by the predictor and the vision trainers."""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path
from typing import Any

from sim.stage import StageError


def claim_state_dir(state_dir: Path, resume: bool, fingerprint: str, read_progress: Callable[[Path], Any]) -> Any:
    """The progress of an earlier run of the same settings in ``state_dir`` (None: start afresh).

    ``resume=false`` wipes the directory first; a run with another fingerprint (settings or data)
    is refused rather than silently continued or overwritten.
    """
    if not resume and state_dir.exists():
        shutil.rmtree(state_dir)
    previous = read_progress(state_dir)
    if previous is not None and previous.fingerprint != fingerprint:
        raise StageError(
            f"state_dir={state_dir} holds a run with other settings or training data; "
            "rerun with resume=false to start over, or give another state_dir"
        )
    return previous
