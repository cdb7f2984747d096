# @package _global_
# experiment=predictive_td3 in the frame of the risk-aware predictive planner (obs.predictive_risk=0.25: the
# `predictive_risk` baseline, whose search also ranks nodes by how much of the cells around them an obstacle can
# reach one step later; sota_runs/navigation/levers/predictive_risk/): the network learns where that stronger
# classical planner is wrong. python train.py experiment=predictive_risk_td3 [seed=S]
defaults:
  - predictive_td3

obs:
  predictive_risk: 0.25
