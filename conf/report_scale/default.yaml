# @package scale
# Default scale: the numbers docs/BENCHMARKS.md reports (make demo's predictor, the vision
# defaults, 30 missions per type, 10 exploration scenes per suite). Hours on 2 cores.
name: default
seed: 0
threads: 2
predictor:
  augment: []
  train: [experiment=predictor_best]
  train_examples: 0            # 0 = all of train
  eval_examples_per_split: 0   # 0 = every example
  nn_train_examples: 0         # 0 = all of train
vision:
  scenes: 120
  image_size: 128
  train_steps: 400
  batch_size: 4
  max_minutes: 40.0
  eval_frames: 0
missions:
  per_type: 30
  backends: [oracle, maskrcnn]
  fidelity: fast
  limit: 0
exploration:
  scenes_per_suite: 10
  first_seed: 8000
  suites: [drawers, doors, drawers_and_doors, recursive, obstruction, intervention]
  methods: [commonsense, naive]
  acsg_seed: 3
performance:
  parse_n: 300
  train_steps: 30
