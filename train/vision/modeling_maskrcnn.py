"""The vision model: torchvision's Mask R-CNN, built without downloaded weights.

    config -> backbone (mobilenet_v3_large or resnet50, + FPN) -> RPN -> box head -> mask head

``VisionModel.predict`` takes RGB frames and returns :class:`Detection` lists named by the class
list; ``save_pretrained`` / ``from_pretrained`` keep ``model.safetensors`` and ``config.json``
together (the class list is in the config).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from train.vision.configuration_maskrcnn import ClassListMismatch, MaskRCNNConfig
from train.vision.detection import Detection, check_rgb

WEIGHTS_NAME = "model.safetensors"


def build_maskrcnn(config: MaskRCNNConfig) -> nn.Module:
    from torchvision.models.detection import MaskRCNN
    from torchvision.models.detection.anchor_utils import AnchorGenerator
    from torchvision.models.detection.backbone_utils import mobilenet_backbone, resnet_fpn_backbone

    if not config.class_names:
        raise ValueError("the vision config has an empty class list")
    if config.backbone == "mobilenet_v3_large":
        backbone = mobilenet_backbone(
            backbone_name="mobilenet_v3_large",
            weights=None,
            fpn=True,
            norm_layer=nn.BatchNorm2d,  # trained from scratch: real batch norm, not frozen statistics
            trainable_layers=6,
            returned_layers=list(config.returned_layers),
        )
        n_maps = len(config.returned_layers) + 1  # + the max-pool level
    else:
        backbone = resnet_fpn_backbone(
            backbone_name="resnet50", weights=None, norm_layer=nn.BatchNorm2d, trainable_layers=5
        )
        n_maps = 5
    anchors = AnchorGenerator(
        sizes=(tuple(config.anchor_sizes),) * n_maps, aspect_ratios=(tuple(config.aspect_ratios),) * n_maps
    )
    from torchvision.models.detection.faster_rcnn import FastRCNNPredictor, TwoMLPHead
    from torchvision.models.detection.mask_rcnn import MaskRCNNHeads, MaskRCNNPredictor

    out = backbone.out_channels
    mask_layers = tuple(config.mask_head_layers)
    return MaskRCNN(
        backbone,
        box_head=TwoMLPHead(out * 7 * 7, config.box_head_size),
        box_predictor=FastRCNNPredictor(config.box_head_size, config.num_classes),
        mask_head=MaskRCNNHeads(out, mask_layers, 1),
        mask_predictor=MaskRCNNPredictor(mask_layers[-1], mask_layers[-1], config.num_classes),
        min_size=config.image_size,
        max_size=config.image_size,
        rpn_anchor_generator=anchors,
        rpn_batch_size_per_image=config.rpn_batch_size_per_image,
        box_batch_size_per_image=config.box_batch_size_per_image,
        box_detections_per_img=config.detections_per_image,
        box_score_thresh=config.eval_score_threshold,
    )


def proposal_count(n: Any) -> int | None:
    """A region-proposal cap from a config or argument (None: the model's own); a ValueError unless positive."""
    if n is None:
        return None
    if isinstance(n, bool) or not isinstance(n, int | float) or int(n) != n or int(n) < 1:
        raise ValueError(f"vision proposals must be a positive whole count (or null: the model's own), got {n!r}")
    return int(n)


class VisionModel(nn.Module):
    def __init__(self, config: MaskRCNNConfig):
        super().__init__()
        self.config = config
        self.net = build_maskrcnn(config)

    def forward(self, images: list[torch.Tensor], targets: list[dict[str, torch.Tensor]] | None = None):
        return self.net(images, targets)

    @torch.no_grad()
    def predict(
        self,
        frames: list[np.ndarray] | np.ndarray,
        score_threshold: float | None = None,
        proposals: int | None = None,
    ) -> list[list[Detection]]:
        """Detections per frame, at ``score_threshold`` (default: the config's eval threshold).

        ``proposals`` caps the region proposals kept after the RPN's NMS for this call (default: the
        model's own, 1,000); box and mask heads then run on at most that many regions."""
        proposals = proposal_count(proposals)
        if isinstance(frames, np.ndarray) and frames.ndim == 3:
            frames = [frames]
        thr = self.config.eval_score_threshold if score_threshold is None else float(score_threshold)
        images = [check_rgb(f) for f in frames]
        if not images:
            return []
        was_training = self.training
        self.eval()
        device = next(self.parameters()).device
        tensors = [torch.from_numpy(im).permute(2, 0, 1).float().div(255.0).to(device) for im in images]
        # boxes under the threshold are dropped before the mask head, not after it: the same detections,
        # without masks computed for up to detections_per_image boxes nobody keeps
        heads, rpn = self.net.roi_heads, self.net.rpn
        keep_thr, heads.score_thresh = heads.score_thresh, thr - 1e-6  # torchvision keeps scores > it
        keep_top = rpn._post_nms_top_n["testing"]
        if proposals is not None:
            rpn._post_nms_top_n["testing"] = proposals
        try:
            outputs = self.net(tensors)
        finally:
            heads.score_thresh = keep_thr
            rpn._post_nms_top_n["testing"] = keep_top
            if was_training:
                self.train()
        names = self.config.class_names
        result = []
        for out in outputs:
            dets = []
            masks = (out["masks"][:, 0] >= self.config.mask_threshold).cpu().numpy()
            for label, score, mask in zip(out["labels"].tolist(), out["scores"].tolist(), masks, strict=True):
                if score >= thr and mask.any() and 1 <= label <= len(names):
                    dets.append(Detection(names[label - 1], float(score), mask))
            result.append(dets)
        return result

    # -- checkpoints ------------------------------------------------------------------------------
    def save_pretrained(self, directory: str | Path) -> Path:
        from safetensors.torch import save_file

        d = Path(directory)
        d.mkdir(parents=True, exist_ok=True)
        save_file({k: v.contiguous() for k, v in self.state_dict().items()}, str(d / WEIGHTS_NAME))
        self.config.save(d)
        return d

    @classmethod
    def from_pretrained(
        cls, directory: str | Path, class_names: list[str] | None = None, device: str = "cpu"
    ) -> VisionModel:
        """Load a checkpoint; with ``class_names`` it must have been trained for exactly that list."""
        from safetensors.torch import load_file

        d = Path(directory)
        config = MaskRCNNConfig.load(d)
        config.check_classes(class_names)
        model = cls(config)
        state = load_file(str(d / WEIGHTS_NAME), device="cpu")
        own = model.state_dict()
        bad = [k for k, v in state.items() if k in own and own[k].shape != v.shape]
        if bad:
            raise ClassListMismatch(
                f"{d}: weights do not fit the config ({bad[0]} has shape {tuple(state[bad[0]].shape)})"
            )
        missing, unexpected = model.load_state_dict(state, strict=False)
        if missing or unexpected:
            raise ValueError(f"{d}: weights do not fit the config (missing {missing[:3]}, unexpected {unexpected[:3]})")
        return model.to(device).eval()
