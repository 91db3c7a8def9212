# beast-train: train the text-only action predictor on the augmented data.
#   beast-train                                            the paper's recipe on artifacts/data
#   beast-train data_dir=/tmp/data out_dir=/tmp/predictor
#   beast-train experiment=predictor_tiny                  a quick look at the same code paths
#   beast-train -m seed=1,2 'out_dir=/tmp/predictor_${seed}'
# An interrupted run resumes from state_dir when the same command is run again.
defaults:
  - train_schema
  - paths: default
  - data: augmented
  - model: predictor
  - trainer: default
  - hydra: default
  - _self_
  - experiment: null

seed: 0
data_dir: ${paths.data}
out_dir: ${paths.artifacts}/checkpoints/predictor
state_dir: ${out_dir}_state   # resumable checkpoints (weights, optimizer, RNG, data position)
cache_dir: ${paths.artifacts}/cache/encoder
ontology_dir: ${paths.conf}/ontology
progress: true
resume: true
package: true                  # package the result as the runtime bundle that `beast parse` loads
runtime_dir: ${paths.runtime}
vision_runtime_dir: ${paths.artifacts}/runtime_vision   # included in the bundle as vision/ when present
