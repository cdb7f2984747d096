ae:
  kind: paper
  grid_size: ${oc.select:env.grid_size,40}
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
  threads: 2
logger:
  kind: csv
  project: aenav
  mode: offline
device: cpu
progress: true
