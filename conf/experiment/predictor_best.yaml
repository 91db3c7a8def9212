# @package _global_
# Our recipe for beast-train (beyond the paper): a 10x higher learning rate decayed faster,
# more epochs, then the paper's fine-tuning on the training examples still wrong.
trainer:
  epochs: 12
  finetune_epochs: 3
  lr: 1.0e-3
  lr_gamma: 0.8
