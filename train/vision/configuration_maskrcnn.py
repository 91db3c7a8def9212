"""Configuration of the vision model: backbone, input size, anchors, thresholds, and the class list.

Saved beside the weights as ``config.json``; the class list travels with the checkpoint, so a
checkpoint loaded for another class list fails with :class:`ClassListMismatch` instead of
silently naming objects wrongly.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

from sim.files import atomic_write_json

BACKBONES = ("mobilenet_v3_large", "resnet50")


class ClassListMismatch(ValueError):
    """A checkpoint trained on one class list, asked to serve another."""


@dataclass
class MaskRCNNConfig:
    backbone: str = "mobilenet_v3_large"  # or resnet50 (heavier; the GPU configuration)
    # mobilenet stages returned to the FPN: 1..5 are strides 4, 8, 16, 32, 32. Small objects in
    # 128 px frames need the stride-4/8 maps that torchvision's own mobilenet detector leaves out.
    returned_layers: list[int] = field(default_factory=lambda: [1, 2, 3, 4])
    image_size: int = 128  # frames are resized so that the side is this (the renders' size: no resize)
    anchor_sizes: list[int] = field(default_factory=lambda: [8, 16, 32, 64, 128])
    aspect_ratios: list[float] = field(default_factory=lambda: [0.5, 1.0, 2.0])
    rpn_batch_size_per_image: int = 128
    box_batch_size_per_image: int = 64  # RoIs sampled per image for the box and mask losses
    # Lighter heads than torchvision's (1024-wide box MLP, four 256-channel mask convs): on a CPU
    # the mask head dominates a step. The GPU configuration restores the standard sizes.
    box_head_size: int = 256
    mask_head_layers: list[int] = field(default_factory=lambda: [128, 128])
    detections_per_image: int = 50
    eval_score_threshold: float = 0.05  # detections kept by the model (COCO metrics rank these)
    score_threshold: float = 0.5  # the runtime's operating point (Arena metrics, grounding)
    mask_threshold: float = 0.5  # mask probability -> binary mask
    class_names: list[str] = field(default_factory=list)  # without the background; from the ontology

    def __post_init__(self) -> None:
        if self.backbone not in BACKBONES:
            raise ValueError(f"backbone {self.backbone!r} is not one of {list(BACKBONES)}")

    @property
    def num_classes(self) -> int:
        return len(self.class_names) + 1  # + background

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> MaskRCNNConfig:
        known = {f.name for f in fields(cls)}
        unknown = set(data) - known - {"_target_"}
        if unknown:
            raise ValueError(f"unknown Mask R-CNN config keys {sorted(unknown)}")
        return cls(**{k: (list(v) if isinstance(v, list | tuple) else v) for k, v in data.items() if k in known})

    def save(self, directory: str | Path) -> Path:
        return atomic_write_json(Path(directory) / "config.json", self.to_dict())

    @classmethod
    def load(cls, directory: str | Path) -> MaskRCNNConfig:
        p = Path(directory) / "config.json"
        if not p.is_file():
            raise FileNotFoundError(
                f"no vision checkpoint at {directory} (missing config.json); train one with beast-train-vision"
            )
        return cls.from_dict(json.loads(p.read_text()))

    def check_classes(self, expected: list[str] | None) -> None:
        if expected is not None and list(expected) != list(self.class_names):
            extra = sorted(set(self.class_names) - set(expected))
            missing = sorted(set(expected) - set(self.class_names))
            raise ClassListMismatch(
                f"the vision checkpoint was trained for {len(self.class_names)} classes, {len(expected)} were asked for"
                f" (checkpoint only: {extra or '-'}; asked only: {missing or '-'}"
                f"{'; same names, other order' if not extra and not missing else ''}); retrain with beast-train-vision"
            )
