# beast-eval-vision: Arena-policy and COCO-style metrics of a vision backend on the rendered dataset.
#   beast-eval-vision                                    maskrcnn checkpoint on the test split
#   beast-eval-vision backend=oracle                     ground truth as predictions (the upper bound)
#   beast-eval-vision data_dir=/tmp/vis checkpoint_dir=/tmp/vision out=/tmp/report
defaults:
  - eval_vision_schema
  - paths: default
  - hydra: default
  - _self_

data_dir: ${paths.data}/vision
split: test
backend: maskrcnn
checkpoint_dir: ${paths.artifacts}/checkpoints/vision
out: ${paths.reports}/vision_${backend}
device: cpu
max_frames: 0                # 0 = every frame of the split
score_threshold: -1.0        # < 0: the checkpoint's operating point (model.score_threshold); oracle 0.5
artefact_area_ratio: 4.0     # a hit counts as the surface artefact when the mask is this much larger ...
artefact_coverage: 0.5       # ... and covers this share of the small instance it resolved to
num_threads: 0
