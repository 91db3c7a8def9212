# @package scale
# CI scale (.ci/run): every code path of every section, small enough for .ci/run to stay well under
# 90 minutes on 2 cores (the report: 60 min here beside two mission runs and a test suite). Counts are printed in the report header.
name: ci
seed: 0
threads: 2
predictor:
  augment: []                  # the paper-scale data (about 5 s to generate); evaluation is subsampled
  train: [experiment=predictor_best, trainer.epochs=4, trainer.finetune_epochs=1, trainer.max_eval_examples=200]
  train_examples: 6000         # trainer.max_train_examples (seeded subset of train)
  eval_examples_per_split: 300 # beast-eval max_examples
  nn_train_examples: 3000      # nearest-neighbour bank
vision:
  weights: benchmarks/weights/maskrcnn_4000  # the committed detector (trained on scenes 0-199, see its README):
                               # evaluated and used by the learned missions; nothing is trained at CI scale
                               # (with weights: "" a detector trains train_steps steps here instead)
  first_seed: 10000            # scenes the committed weights never saw
  scenes: 20                   # rendered scenes, all test scenes when weights are given
  image_size: 128              # the committed weights' input size
  train_steps: 60              # only without weights: a smoke test of training, not a trained model
  batch_size: 4
  max_minutes: 20.0            # training stops (and says so) after this long
  eval_frames: 0               # 0 = every test frame
missions:
  per_type: 2
  backends: [oracle, maskrcnn]
  first_per_type: {}           # both backends on the same 24 missions
  fidelity: fast
  limit: 0                     # 0 = every mission of the suite
exploration:
  scenes_per_suite: 2
  first_seed: 9000
  suites: [drawers, doors, drawers_and_doors, recursive, obstruction, intervention]
  methods: [commonsense, naive]
  acsg_seed: 3                 # the scene whose ACSG is drawn
performance:
  parse_n: 200                 # single-instruction parses timed
  train_steps: 5               # training-throughput steps (batch 64)
