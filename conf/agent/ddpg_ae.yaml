# The name the project's first command used (python train.py env=grid40 agent=ddpg_ae): the paper's DDPG,
# which with the default obs=paper learns from the paper's autoencoder code. The agent itself is agent=ddpg.
defaults:
  - ddpg
