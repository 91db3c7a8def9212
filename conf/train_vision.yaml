# beast-train-vision: train Mask R-CNN on the rendered vision dataset (beast-render-vision).
#   beast-train-vision                                          CPU default (trainer=vision_cpu)
#   beast-train-vision data_dir=/tmp/vis out_dir=/tmp/vision trainer.steps=20
#   beast-train-vision experiment=vision_gpu                    resnet50, GPU schedule
# An interrupted run resumes from state_dir when the same command is run again.
defaults:
  - train_vision_schema
  - paths: default
  - model: maskrcnn
  - trainer: vision_cpu
  - hydra: default
  - _self_
  - experiment: null

seed: 0
data_dir: ${paths.data}/vision
out_dir: ${paths.artifacts}/checkpoints/vision
state_dir: ${out_dir}_state
runtime_dir: ${paths.artifacts}/runtime_vision   # the runtime copy (weights + class list) grounding loads
bundle_dir: ${paths.runtime}   # the runtime bundle, when it exists, gets the weights too (vision/)
package: true
package_dtype: float32        # float16: half the bytes (weights kept in benchmarks/weights/), loaded as float32
progress: true
resume: true
init_from: ""                 # start from an earlier run's out_dir (fine-tune on new data); '' = from scratch
