# @package _global_
# Table 1 of the paper on this machine's budget: the paper's DDPG (agent=ddpg) on the flattened grid (obs=raw)
# or on the autoencoder code (obs=paper) at one update per env step, 8 robots, one thread per run so that two
# runs share a 2-core CPU. Frames are capped (the paper used up to 5.8M steps); "converged" is the rule of
# conf/train.yaml's convergence (success >= 0.9 for 3 evaluations in a row) on 200 held-out episodes.
#   python train.py -m experiment=table1 obs=raw env=grid10,grid20,grid40 seed=0,1,2
#   python train.py -m experiment=table1 obs=paper env=grid40 seed=0,1,2
# Runs land in <sweep dir>/ddpg_<obs>_grid<N>/seed<S> (ddpg_raw_grid10, ddpg_paper_grid40, ...).
defaults:
  - override /agent: ddpg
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
    subdir: ${agent.name}_${hydra:runtime.choices.obs}_grid${env.grid_size}/seed${seed}
