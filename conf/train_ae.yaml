# python -m aenav.encoders.train [ae=paper|ego] [logger=csv|wandb|none] [ae.epochs=N] ...
defaults:
  - train_ae_schema
  - ae: paper
  - logger: csv
  - _self_

hydra:
  run:
    dir: outputs/train_ae/${ae.kind}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/train_ae/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
