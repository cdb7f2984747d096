# @package _global_
# The navigating configuration on static maps: TD3 on the local view with the episode's visit counts
# (agent=td3, obs=local, obs.visits=true), 32 robots, one update per two env steps, one thread (two runs
# share a 2-core machine). python train.py experiment=local_td3 [seed=S]
defaults:
  - override /env: grid40
  - override /obs: local
  - override /agent: td3
  - override /logger: csv

train:
  num_envs: 32
  frames_per_batch: 64
  updates_per_batch: 32
  total_frames: 240000
  threads: 1
  eval_every: 20000
  eval_episodes: 200
  checkpoint_every: 100000

obs:
  visits: true

# How the agent acts and is rewarded (the env's side): a 2-D action whose atan2 is the heading, the progress
# reward (d_prev - d_new)/d0 - 0.1 per step, +-10 at the goal / on a collision.
env:
  action: vector
  reward: progress
  reward_terminal: 10.0
  step_cost: 0.1
