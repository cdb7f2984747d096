"""Train an agent: ``python train.py env=grid40 agent=ddpg_ae`` (Hydra; see ``conf/train.yaml``).

The command line alone: the loop is :func:`aenav.training.loop.train`.
"""

from __future__ import annotations

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from aenav.config import CONF_DIR, TrainConfig, register_configs
from aenav.encoders.provider import MissingAutoencoder
from aenav.training.checkpoint import load_training_state
from aenav.training.loop import report, train


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="train")
def _main(cfg: DictConfig) -> None:
    run: TrainConfig = OmegaConf.to_object(cfg)
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    resume = None
    if run.resume:
        # Go on with the saved run exactly as it was configured, in its own run dir.
        resume = load_training_state(run.resume)
        run = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(TrainConfig), resume["config"]))
        run_dir = resume["path"].parent
    try:
        summary = train(run, run_dir, resume)
    except MissingAutoencoder as err:  # a missing artefact is the user's to fix: say how, no traceback
        raise SystemExit(f"aenav train: {err}") from None
    print(report(summary, run_dir))


def main() -> None:
    register_configs()  # the typed schemas, before Hydra composes (not at import: no side effects)
    _main()


if __name__ == "__main__":
    main()
