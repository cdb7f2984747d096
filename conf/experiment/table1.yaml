# @package _global_
# Table 1 of the paper on this machine's budget: the paper's DDPG (agent=ddpg_raw on the flattened grid, or
# agent=ddpg_ae on the autoencoder code) at one update per env step, 8 robots, one thread per run so that two
# runs share a 2-core CPU. Frames are capped (the paper used up to 5.8M steps); "converged" is the rule of
# conf/train.yaml's convergence (success >= 0.9 for 3 evaluations in a row) on 200 held-out episodes.
#   python train.py -m experiment=table1 agent=ddpg_raw env=grid10,grid20,grid40 seed=0,1,2
defaults:
  - override /logger: csv

train:
  total_frames: 20000
  eval_every: 2500
  eval_episodes: 200
  threads: 1
  checkpoint_every: 1000000

progress: false

hydra:
  sweep:
    dir: sota_runs/table1/runs
    subdir: ${hydra:runtime.choices.agent}_grid${env.grid_size}/seed${seed}
