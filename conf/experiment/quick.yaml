# @package _global_
# A run of about a minute on a CPU: the paper's agent on a small budget. The README's main job.
defaults:
  - override /logger: csv

train:
  total_frames: 6400
  eval_every: 2000
  eval_episodes: 100
  compile: false  # a one-minute run would spend on compiling about what compiling saves
