forecast:
  depth: 8
  horizon: 3
  channels: 16
  dilations:
  - 1
  - 2
  - 3
  - 4
  velocity_bank: 0
  grid_size: 40
  map_kind: mixed
  v_max_low: 0.25
  v_max_high: 1.0
  speed_mix: 4
  sequences: 64
  sequence_steps: 60
  refresh_every: 100
  updates: 6000
  batch_size: 32
  lr: 0.001
  lr_final: 0.0003
  seed: 0
  eval_sequences: 64
  eval_seed: 1000003
  threads: 1
logger:
  kind: none
  project: aenav
  mode: offline
progress: false
