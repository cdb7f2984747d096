ae:
  kind: ego
  grid_size: ${oc.select:env.grid_size,40}
  patch_size: 15
  hidden:
  - 256
  code_size: 32
  n_maps: 100000
  test_fraction: 0.2
  data_seed: 0
  epochs: 30
  lr: 0.001
  batch_size: 64
  train_seed: 0
  checkpoint: null
  cache_dir: checkpoints/ae
  threads: 2
logger:
  kind: csv
  project: aenav
  mode: offline
device: cpu
progress: true
