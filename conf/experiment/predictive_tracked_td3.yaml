# @package _global_
# experiment=predictive_risk_td3 in the frame of the tracked predictive planner (obs.predictive_depth=8: the
# `predictive_tracked` baseline, whose bound also tests motion hypotheses against the last eight grids;
# sota_runs/navigation/levers/tracked_history/): the network learns where that stronger classical planner is
# wrong. python train.py experiment=predictive_tracked_td3 [seed=S]
defaults:
  - predictive_risk_td3

obs:
  predictive_depth: 8
