# beast-trajectory: run expert missions and add the trajectory_train / trajectory_val splits to a
# data dir (the augment output: hf/ DatasetDict + <split>.jsonl).
#   beast-trajectory                                       20 kept episodes per mission type into artifacts/data
#   beast-trajectory data_dir=/tmp/data episodes_per_type=5
#   beast-trajectory mission_types=[heat_deliver,find_hidden]
defaults:
  - trajectory_schema
  - paths: default
  - hydra: default
  - _self_
  - experiment: null

data_dir: ${paths.data}
phrases: ${paths.conf}/grammar/trajectory_instructions.yaml
episodes_per_type: 20
max_seeds_per_type: 60
seed_start: 0
mission_types: []
styles: [goal, high_level, step_by_step]
val_fraction: 0.2
fidelity: fast
progress: true
