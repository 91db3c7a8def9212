# @package _global_
# A quick run of the predictor's code paths: 1+1 epochs on 512 examples, 200 per split evaluated.
trainer:
  epochs: 1
  finetune_epochs: 1
  max_train_examples: 512
  max_eval_examples: 200
  checkpoint_every_steps: 4
