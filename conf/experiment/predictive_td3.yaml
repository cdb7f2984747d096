# @package _global_
# experiment=route_td3_moving acting in the frame of the `predictive` planner (env.action=predictive_frame): the
# x-axis of the action vector is the heading of the classical space-time planner (a 3-step heading search against
# where obstacles can be, bounded from the last three grids; on a grid that stays, down the goal's distance field),
# which the network also sees (obs.predictive=true). The untrained actor outputs that heading, (0.8, 0), and the
# actor loss pulls it back there (agent.prior_weight) unless the critic sees a clear gain: the network learns only
# where the classical planner is wrong. python train.py experiment=predictive_td3 [seed=S]
defaults:
  - route_td3_moving

env:
  action: predictive_frame

obs:
  predictive: true
