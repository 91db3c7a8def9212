"""What every vision backend returns: one instance mask with its class and confidence.

Numpy only, so the runtime's oracle backend and the metrics need neither torch nor torchvision.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


class VisionInputError(ValueError):
    """A frame or mask the vision code cannot use (wrong shape, wrong dtype, empty); one line."""


@dataclass
class Detection:
    label: str  # a class name of the vision class list (an ontology symbol or ``handle``)
    score: float  # confidence in [0, 1]; the oracle gives 1.0
    mask: np.ndarray  # (H, W) bool, over the camera image
    instance: str | None = None  # the world's instance id, when known (oracle backend)

    @property
    def area(self) -> int:
        return int(self.mask.sum())


def check_rgb(rgb: np.ndarray) -> np.ndarray:
    """An (H, W, 3) uint8 image, or a clear error."""
    a = np.asarray(rgb)
    if a.ndim != 3 or a.shape[2] != 3 or a.shape[0] == 0 or a.shape[1] == 0:
        raise VisionInputError(f"expected an RGB image of shape (H, W, 3), got shape {a.shape}")
    if a.dtype != np.uint8:
        if np.issubdtype(a.dtype, np.floating) and a.size and float(np.nanmax(a)) <= 1.0:
            a = (np.clip(a, 0.0, 1.0) * 255).round()
        a = np.clip(a, 0, 255).astype(np.uint8)
    return a


def check_mask(mask: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """A bool mask of ``shape``, or a clear error naming both shapes."""
    m = np.asarray(mask)
    if m.shape != tuple(shape):
        raise VisionInputError(f"mask of shape {m.shape} does not match the image shape {tuple(shape)}")
    return m.astype(bool)
