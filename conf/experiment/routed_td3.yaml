# @package _global_
# experiment=local_td3 on maps that teach routing (env.map_kind=mixed: rooms, mazes, walls, clusters and the paper's
# scatter, a fifth each), seeing the goal's octile distance field around the robot (obs.field=true).
# python train.py experiment=routed_td3 [seed=S]
defaults:
  - local_td3

env:
  map_kind: mixed

obs:
  field: true
