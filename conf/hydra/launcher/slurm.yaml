# hydra/launcher=slurm: submitit on a Slurm cluster, one CPU job per run (edit partition / account).
defaults:
  - submitit_slurm

timeout_min: 120
cpus_per_task: 2
mem_gb: 8
nodes: 1
tasks_per_node: 1
