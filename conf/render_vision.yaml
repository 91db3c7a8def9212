# beast-render-vision: render the vision dataset (RGB, depth, instance masks, classes) from seeded scenes.
#   beast-render-vision                                   120 scenes, 128 px, artifacts/data/vision
#   beast-render-vision data.n_scenes=3 data.image_size=64 out_dir=/tmp/vis
# Scenes are split train/val/test by scene (data.fractions), never by frame.
defaults:
  - render_vision_schema
  - paths: default
  - hydra: default
  - _self_
  - experiment: null

out_dir: ${paths.data}/vision
progress: true
data:
  seeds: []          # explicit scene seeds; empty means first_seed .. first_seed + n_scenes - 1
  first_seed: 0
  n_scenes: 120
  image_size: 128
  goto_views: 4      # fixtures visited per scene (those holding objects first)
  wrist_views: true  # ... and at each, the explorer's wrist-camera scan and front views (conf/explore camera)
  inspect_views: 2   # open fixtures per scene looked into with the wrist camera (the explorer's inspect view)
  look_around: true  # the start pose and three quarter turns
  held_views: 1      # objects picked up per scene
  p_open: 0.5        # chance each openable fixture starts open
  min_pixels: 4      # smaller instances are not listed (they stay in the instance map)
  handle: true       # door and drawer handles as their own `handle` instances
  split_seed: 0
  fractions: {train: 0.8, val: 0.1, test: 0.1}
