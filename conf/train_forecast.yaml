# python -m aenav.forecast.train [forecast.seed=K] [forecast.updates=N] [logger=csv|wandb|none] ...
defaults:
  - train_forecast_schema
  - forecast: default
  - logger: csv
  - _self_

progress: true

hydra:
  run:
    dir: outputs/train_forecast/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/train_forecast/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
