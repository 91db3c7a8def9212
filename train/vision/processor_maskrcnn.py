"""From rendered frames to Mask R-CNN inputs and targets, and the training-time transforms.

A target holds one entry per listed instance of at least ``min_pixels`` pixels: its mask from the
frame's instance map, its tight box, and its class index (1-based; 0 is the background).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from train.vision.detection import VisionInputError, check_rgb
from train.vision.render_dataset import VisionFrame


@dataclass
class Augment:
    hflip: float = 0.5  # probability of a horizontal flip
    brightness: float = 0.2  # multiplicative jitter, +-; 0 disables
    # no hue jitter: colour is a property the grounding reads from the pixels


def targets_from_instances(
    instance: np.ndarray, instance_ids: list[str], classes: dict[str, str], class_names: list[str], min_pixels: int = 4
) -> dict[str, torch.Tensor]:
    """Boxes (N, 4) xyxy, labels (N,), masks (N, H, W) uint8 for the listed instances."""
    if instance.ndim != 2:
        raise VisionInputError(f"an instance map must be (H, W), got shape {instance.shape}")
    index = {c: i + 1 for i, c in enumerate(class_names)}
    boxes, labels, masks = [], [], []
    for iid, cls in classes.items():
        if cls not in index or iid not in instance_ids:
            continue
        m = instance == instance_ids.index(iid)
        if int(m.sum()) < min_pixels:
            continue
        ys, xs = np.nonzero(m)
        boxes.append([xs.min(), ys.min(), xs.max() + 1, ys.max() + 1])
        labels.append(index[cls])
        masks.append(m)
    h, w = instance.shape
    return {
        "boxes": torch.tensor(boxes, dtype=torch.float32).reshape(-1, 4),
        "labels": torch.tensor(labels, dtype=torch.int64),
        "masks": torch.from_numpy(np.stack(masks).astype(np.uint8))
        if masks
        else torch.zeros((0, h, w), dtype=torch.uint8),
    }


class MaskRCNNProcessor:
    def __init__(self, class_names: list[str], min_pixels: int = 4, augment: Augment | None = None):
        self.class_names, self.min_pixels, self.augment = list(class_names), min_pixels, augment

    @staticmethod
    def image_tensor(rgb: np.ndarray) -> torch.Tensor:
        return torch.from_numpy(check_rgb(rgb)).permute(2, 0, 1).float().div(255.0)

    def sample(self, frame: VisionFrame, rng: np.random.Generator | None = None) -> tuple[torch.Tensor, dict]:
        """(image (3, H, W) in [0, 1], target) for one frame, transformed when ``rng`` is given."""
        rgb, inst = frame.rgb, frame.instance
        if rng is not None and self.augment is not None:
            if rng.random() < self.augment.hflip:
                rgb, inst = rgb[:, ::-1], inst[:, ::-1]
            if self.augment.brightness > 0:
                f = 1.0 + rng.uniform(-self.augment.brightness, self.augment.brightness)
                rgb = np.clip(rgb.astype(np.float32) * f, 0, 255).astype(np.uint8)
        rgb, inst = np.ascontiguousarray(rgb), np.ascontiguousarray(inst)
        target = targets_from_instances(inst, frame.instance_ids, frame.classes, self.class_names, self.min_pixels)
        return self.image_tensor(rgb), target
