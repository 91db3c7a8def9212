# The BEAST vision model (paper Section 3.5): torchvision Mask R-CNN, trained from scratch here
# (no weights can be downloaded). The class list comes from the dataset (ontology + handle).
_target_: train.vision.configuration_maskrcnn.MaskRCNNConfig
backbone: mobilenet_v3_large   # or resnet50
returned_layers: [1, 2, 3, 4]  # mobilenet stages into the FPN: strides 4, 8, 16, 32
image_size: 128                # the rendered size: frames are not resized
anchor_sizes: [8, 16, 32, 64, 128]
aspect_ratios: [0.5, 1.0, 2.0]
rpn_batch_size_per_image: 128
box_batch_size_per_image: 64
box_head_size: 256             # torchvision: 1024
mask_head_layers: [128, 128]   # torchvision: [256, 256, 256, 256]
detections_per_image: 50
eval_score_threshold: 0.05     # kept for COCO-style ranking
score_threshold: 0.5           # the runtime's operating point (Arena metrics, grounding)
mask_threshold: 0.5
class_names: []                # empty: the dataset's class list
