# python train.py [env=grid10|grid20|grid40|grid40_moving] [agent=ddpg_ae|ddpg_raw] [ae=...] [logger=...]
#                 [experiment=...] [seed=S] [device=cpu|cuda]
defaults:
  - train_schema
  - env: grid40
  - ae: paper
  - agent: ddpg_ae
  - logger: wandb
  - _self_
  - optional experiment: null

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
