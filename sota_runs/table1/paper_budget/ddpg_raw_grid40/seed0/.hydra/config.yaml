env:
  grid_size: 40
  map_size: 4.0
  step_size: 0.1
  goal_radius: 0.1
  max_steps: 200
  min_obstacles: null
  max_obstacles: null
  map_kind: scatter
  moving: false
  v_max: 1.0
  still_fraction: 0.0
  dt: 0.1
  min_start_target_distance: 1.0
  reward_goal: 100.0
  reward_collision: -100.0
  reward_out_of_map: -100.0
  contact_tolerance: 1.0e-06
  action: heading
  reward: task
  reward_terminal: 10.0
  reward_failure: null
  step_cost: 0.0
  route_clearance: 0.3
  shield: false
  shield_penalty: 0.0
obs:
  kind: raw
  patch_size: 11
  pose: absolute
  history: 1
  visits: false
  field: false
  route: false
  predictive: false
  predictive_risk: 0.0
  predictive_depth: 3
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
  name: ddpg
  actor_hidden:
  - 1024
  - 256
  actor_activation: tanh
  actor_start: null
  prior_weight: 0.0
  critic_hidden:
  - 256
  critic_activation: relu
  gamma: 0.9
  tau: 0.001
  target_update_every: 1
  actor_lr: 0.0001
  critic_lr: 0.001
  buffer_size: 10000
  batch_size: 128
  init_random_frames: 500
  noise_std: 0.5
  noise_decay: 0.995
  policy_noise: 0.2
  noise_clip: 0.5
  policy_delay: 2
logger:
  kind: csv
  project: aenav
  mode: offline
train:
  num_envs: 8
  frames_per_batch: 64
  updates_per_batch: 64
  total_frames: 480000
  eval_every: 10000
  eval_episodes: 200
  eval_seed: 1000000007
  checkpoint_every: 5000
  keep_checkpoints: false
  threads: 1
  compile: true
  compact_buffer: true
  link_next: true
convergence:
  success: 0.9
  hold: 3
seed: 0
device: cpu
progress: false
resume: sota_runs/table1/paper_budget/ddpg_raw_grid40/seed0/checkpoint.pt
