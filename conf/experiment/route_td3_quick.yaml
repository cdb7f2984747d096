# @package _global_
# experiment=route_td3 on a quick budget (a few minutes on two CPU cores): the second half of `make demo`.
defaults:
  - route_td3

train:
  total_frames: 20000
  eval_every: 10000
  threads: 2
