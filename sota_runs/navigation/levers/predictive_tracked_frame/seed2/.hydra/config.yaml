env:
  grid_size: 40
  map_size: 4.0
  step_size: 0.1
  goal_radius: 0.1
  max_steps: 200
  min_obstacles: null
  max_obstacles: null
  map_kind: mixed
  moving: true
  v_max: 1.0
  still_fraction: 0.0
  dt: 0.1
  min_start_target_distance: 1.0
  reward_goal: 100.0
  reward_collision: -100.0
  reward_out_of_map: -100.0
  contact_tolerance: 1.0e-06
  action: predictive_frame
  reward: route_progress
  reward_terminal: 10.0
  reward_failure: null
  step_cost: 0.1
  route_clearance: 0.3
  shield: false
  shield_penalty: 0.0
obs:
  kind: local
  patch_size: 11
  pose: relative
  history: 2
  visits: true
  field: true
  route: true
  predictive: true
  predictive_risk: 0.25
  predictive_depth: 8
  bounds: false
ae:
  kind: paper
  grid_size: ${env.grid_size}
  patch_size: 15
  hidden:
  - 100
  code_size: 10
  n_maps: 100000
  test_fraction: 0.2
  data_seed: 0
  epochs: 100
  lr: 0.0001
  batch_size: 32
  train_seed: 0
  checkpoint: null
  cache_dir: checkpoints/ae
  train_missing: false
  threads: 2
agent:
  name: td3
  actor_hidden:
  - 128
  - 128
  actor_activation: relu
  actor_start:
  - 0.8
  - 0.0
  prior_weight: 0.5
  critic_hidden:
  - 128
  - 128
  critic_activation: relu
  gamma: 0.99
  tau: 0.005
  target_update_every: 1
  actor_lr: 0.0003
  critic_lr: 0.0003
  buffer_size: 200000
  batch_size: 256
  init_random_frames: 5120
  noise_std: 0.25
  noise_decay: 1.0
  policy_noise: 0.2
  noise_clip: 0.5
  policy_delay: 2
logger:
  kind: csv
  project: aenav
  mode: offline
train:
  num_envs: 32
  frames_per_batch: 64
  updates_per_batch: 32
  total_frames: 100000
  eval_every: 20000
  eval_episodes: 200
  eval_seed: 1000000007
  checkpoint_every: 100000
  keep_checkpoints: false
  threads: 1
  compile: true
  compact_buffer: true
  link_next: true
convergence:
  success: 0.9
  hold: 3
seed: 2
device: cpu
progress: false
resume: null
