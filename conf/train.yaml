# python train.py [env=grid10|grid20|grid40|grid40_moving] [obs=paper|raw|ego|local] [ae=paper|ego]
#                 [agent=ddpg|ddpg_ae|td3] [logger=...] [experiment=...] [seed=S] [device=cpu|cuda]
# The defaults are the paper's method: its DDPG on its autoencoder's code of the 40x40 grid.
defaults:
  - train_schema
  - env: grid40
  - ae: paper
  - obs: paper  # after ae: obs=ego picks ae=ego
  - agent: ddpg_ae
  - logger: wandb
  - _self_
  - optional experiment: null

ae:
  grid_size: ${env.grid_size}  # the grid size is the env's; the autoencoder reads that grid

hydra:
  run:
    dir: outputs/train/${hydra.job.override_dirname}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/train/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}_${hydra.job.override_dirname}
  job:
    config:
      override_dirname:
        exclude_keys: [hydra.run.dir, progress]
