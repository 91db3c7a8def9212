# A Slurm cluster through submitit: beast-train -m ... hydra/launcher=cluster
# (hydra/launcher=submitit_local runs the same jobs as local processes, for a dry run).
defaults:
  - submitit_slurm

timeout_min: 240
cpus_per_task: 8
gpus_per_node: 1
tasks_per_node: 1
mem_gb: 32
nodes: 1
partition: null          # set your partition: hydra.launcher.partition=gpu
