# @package hydra
run:
  dir: ${paths.artifacts}/hydra/${hydra.job.name}/${now:%Y-%m-%d_%H-%M-%S}
sweep:
  dir: ${paths.artifacts}/hydra/${hydra.job.name}/multirun_${now:%Y-%m-%d_%H-%M-%S}
  subdir: ${hydra.job.num}
job:
  chdir: false
  name: ${hydra.job.config_name}   # output dirs named after the stage (augment, train, ...)
callbacks:
  sweep_summary:               # after -m: sweep_summary.md / .csv of every job's metrics
    _target_: sim.sweep.SweepSummary
