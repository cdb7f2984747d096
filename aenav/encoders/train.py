"""Train an autoencoder alone (config group ``ae``), report its quality, save it.

    python -m aenav.encoders.train ae=paper           # the paper's AE (Tables 2–3)
    python -m aenav.encoders.train ae=ego logger=wandb
    aenav train-ae ae=paper ae.epochs=10              # the same, through the console script

The checkpoint lands in the run dir (``ae.pt``) and in ``ae.cache_dir``, where agent
runs with the same ``ae`` config find it instead of training again.
"""

from __future__ import annotations

from pathlib import Path

import hydra
import torch
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from aenav.config import CONF_DIR, TrainAEConfig, register_configs
from aenav.encoders.provider import train_and_save
from aenav.logger import make_logger
from aenav.task import NavConfig


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="train_ae")
def _main(cfg: DictConfig) -> None:
    run: TrainAEConfig = OmegaConf.to_object(cfg)
    torch.set_num_threads(run.ae.threads)
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    logger = make_logger(run.logger, run_dir, exp_name=f"ae_{run.ae.kind}")
    checkpoint, report = train_and_save(
        run.ae, NavConfig(grid_size=run.ae.grid_size), run_dir, logger=logger, device=run.device, progress=run.progress
    )
    print(report)
    print(f"checkpoint: {run_dir / 'ae.pt'} (cached as {checkpoint.path})")
    print(f"quality report: {run_dir / 'ae_quality.md'}")


def main() -> None:
    register_configs()  # the typed schemas, before Hydra composes (not at import: no side effects)
    _main()


if __name__ == "__main__":
    main()
