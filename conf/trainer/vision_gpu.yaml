# A GPU run: many more steps and larger batches (pair with experiment=vision_gpu for the model).
steps: 20000
batch_size: 16
lr: 1.0e-3
weight_decay: 1.0e-4
warmup_steps: 500
grad_clip: 10.0
checkpoint_every_steps: 1000
log_every_steps: 50
max_train_frames: 0
min_pixels: 4
repeat_factor_threshold: 0.25   # LVIS repeat-factor sampling: frames with rare classes drawn up to sqrt(0.25 / f_c) times as often (0: uniform)
num_threads: 0
device: cuda
max_minutes: 0.0
debug_stop_after_steps: 0
augment: {hflip: 0.5, brightness: 0.2}
