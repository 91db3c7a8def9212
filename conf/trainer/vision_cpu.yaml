# Mask R-CNN on 2 CPU cores: about 2-3 s a step at batch 4, 128 px, so 400 steps in ~15-20 minutes.
steps: 400
batch_size: 4
lr: 1.0e-3
weight_decay: 1.0e-4
warmup_steps: 50
grad_clip: 10.0
checkpoint_every_steps: 50
log_every_steps: 10
max_train_frames: 0
min_pixels: 4
repeat_factor_threshold: 0.25   # LVIS repeat-factor sampling: frames with rare classes drawn up to sqrt(0.25 / f_c) times as often (0: uniform)
num_threads: 0
device: cpu
max_minutes: 40.0           # checkpoint and stop after this long; rerun the command to continue
debug_stop_after_steps: 0
augment: {hflip: 0.5, brightness: 0.2}
