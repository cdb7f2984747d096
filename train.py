"""Train an agent: ``python train.py env=grid40 agent=ddpg_ae`` (see README)."""

from aenav.train import main

if __name__ == "__main__":
    main()
