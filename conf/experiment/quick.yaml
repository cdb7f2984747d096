# @package _global_
# A run of a few minutes on a CPU: the paper's agent, a small budget. The README's main job.
train:
  total_frames: 6000
  eval_every: 2000
  eval_episodes: 100
logger:
  kind: csv
