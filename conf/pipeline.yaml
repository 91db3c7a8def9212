# beast-pipeline: every stage in order, each as its own process with its own overrides.
#   beast-pipeline                                   augment, train (our recipe), eval, at default scale
#   beast-pipeline 'train=["experiment=paper"]'      the paper's training recipe instead
#   beast-pipeline stages=[augment] 'augment=["experiment=small"]'   (quote each override)
defaults:
  - pipeline_schema
  - paths: default
  - hydra: default
  - _self_

stages: [augment, train, eval]
# extra overrides given to each stage (its own config keys)
augment: []
train: [experiment=predictor_best]
eval: []
