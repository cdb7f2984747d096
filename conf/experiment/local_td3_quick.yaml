# @package _global_
# experiment=local_td3 on a quick budget (a few minutes on two CPU cores): the second half of `make demo`.
defaults:
  - local_td3

train:
  total_frames: 40000
  eval_every: 10000
  threads: 2
