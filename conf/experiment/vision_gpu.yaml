# @package _global_
# The larger vision configuration for a GPU: resnet50 FPN, torchvision's standard head sizes,
# frames upscaled to 256 px (render them at 256: beast-render-vision data.image_size=256 data.n_scenes=1000).
defaults:
  - override /trainer: vision_gpu
model:
  backbone: resnet50
  image_size: 256
  box_batch_size_per_image: 256
  box_head_size: 1024
  mask_head_layers: [256, 256, 256, 256]
