# @package _global_
# The navigating configuration for moving obstacles: experiment=local_td3 trained on maps whose obstacles move
# (up to 1 m/s), seeing the previous step's grid as well (obs.history=2). python train.py experiment=local_td3_moving
defaults:
  - local_td3
  - override /env: grid40_moving

obs:
  history: 2
