# beast-eval: evaluate the packaged action predictor (and two baselines) in the layout of the
# BEAST paper's Table 1, with error analysis and plots.
#   beast-eval                                    every validation split of artifacts/data
#   beast-eval external=my.jsonl out=/tmp/ev      any file of {"instruction", "actions", "category"?}
#   beast-eval max_examples=500 baselines=[rule]
defaults:
  - eval_schema
  - paths: default
  - hydra: default
  - _self_

seed: 0
bundle_dir: ${paths.runtime}
data_dir: ${paths.data}
external: ""                 # a JSONL file to evaluate instead of the data splits
out: ${paths.reports}/predictor/${now:%Y-%m-%d_%H-%M-%S}
splits: [unsure, none, navigation, compound, complex, combinations, heldout]
max_examples: 0              # 0 = every example of each split; otherwise a seeded subset
decode: greedy               # greedy (the paper) or beam
beam_size: 4
baselines: [rule, nearest_neighbour]
nn_train_examples: 0         # nearest-neighbour bank: 0 = all of train.jsonl
failures_per_split: 20
confusions: 15
batch_size: 256
cache_dir: ${paths.artifacts}/cache/encoder
paper_table: ${paths.conf}/reference/paper_table1.yaml
progress: true
