# @package hydra
run:
  dir: ${paths.artifacts}/hydra/${hydra.job.name}/${now:%Y-%m-%d_%H-%M-%S}
sweep:
  dir: ${paths.artifacts}/hydra/${hydra.job.name}/multirun_${now:%Y-%m-%d_%H-%M-%S}
  subdir: ${hydra.job.num}
job:
  chdir: false
