# python -m aenav.demo [env=grid10|grid20|grid40|grid40_moving] [episodes=N] [seed=S]
defaults:
  - demo_schema
  - env: grid40
  - _self_

hydra:
  run:
    dir: outputs/demo/${now:%Y-%m-%d_%H-%M-%S}
