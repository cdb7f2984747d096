# @package _global_
# experiment=route_td3 on maps whose obstacles move (up to 1 m/s), seeing the previous step's grid as well
# (obs.history=2). python train.py experiment=route_td3_moving [seed=S]
defaults:
  - route_td3
  - override /env: grid40_moving

obs:
  history: 2
