# beast-eval: evaluate the packaged action predictor (and two baselines) in the layout of the
# BEAST paper's Table 1, with error analysis and plots.
#   beast-eval                                    every validation split of artifacts/data
#   beast-eval external=my.jsonl out=/tmp/ev      any file of {"instruction", "actions", "category"?}
#   beast-eval max_examples=500 baselines=[rule]
#   beast-eval predictor=false explore.enabled=true      the RoboEXP exploration suites instead
defaults:
  - eval_schema
  - paths: default
  - hydra: default
  - _self_

seed: 0
predictor: true              # the action predictor's Table 1 (false: only the exploration suites)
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

explore:                     # RoboEXP metrics over seeded scene suites (runtime/explore/metrics.py)
  enabled: false
  suites: [drawers, doors, drawers_and_doors, recursive, obstruction, intervention]
  size: 4                    # scenes per suite
  seed: 7000                 # first scene seed of every suite
  methods: [commonsense, naive]   # llm too when llm_url is set
  backend: oracle            # oracle | maskrcnn (the trained Mask R-CNN in vision_dir)
  vision_dir: ${paths.artifacts}/runtime_vision
  llm_url: ""                # an OpenAI-compatible endpoint for the llm decision module
