# The paper's recipe: 5 epochs, Adam lr 1e-4, multiplicative LR schedule, then 5 epochs on the
# training examples the model still gets wrong (full-sequence greedy decoding).
epochs: 5
finetune_epochs: 5
batch_size: 64
lr: 1.0e-4
lr_gamma: 0.95             # the learning rate is multiplied by this after every epoch
checkpoint_every_steps: 200
max_train_examples: 0      # 0 = all; otherwise a seeded random subset
num_threads: 0             # torch threads; 0 = torch's default. Resume gives identical results at equal counts
eval_splits: [unsure, none, navigation, compound, complex, combinations, heldout]
max_eval_examples: 0       # 0 = all of each split
eval_batch_size: 256
debug_kill_after_steps: 0  # tests: kill -9 the process after this many steps of a fresh run
