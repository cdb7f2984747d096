# @package _global_
# experiment=routed_td3 acting in the route's frame: the action vector is read relative to the direction of the
# shortest route's next waypoint (env.action=route_frame, 0.3 cells clear of corners), which the network also sees
# (obs.route=true); the untrained actor outputs that heading, (0.8, 0), and the actor loss pulls it back there
# (agent.prior_weight, TD3+BC's form) unless the critic sees a clear gain; progress is measured along the route
# (env.reward=route_progress). 100,000 frames. python train.py experiment=route_td3 [seed=S]
defaults:
  - routed_td3

env:
  action: route_frame
  reward: route_progress

obs:
  route: true

agent:
  actor_start: [0.8, 0.0]
  prior_weight: 0.5

train:
  total_frames: 100000  # the route's heading is right from the start: success is flat from 20,000 frames on
