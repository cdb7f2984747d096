"""Train the obstacle forecaster (config group ``forecast``), save it with its held-out losses.

    python -m aenav.forecast.train                          # -> outputs/train_forecast/.../forecast.pt
    aenav train-forecast forecast.updates=200 logger=none   # a quick one, through the console script

``forecast.pt`` is what ``--policy forecast:PATH`` (``aenav evaluate``, ``aenav plan``) and
:class:`aenav.planners.forecast.ForecastPlanner` load.
"""

from __future__ import annotations

import json
from pathlib import Path

import hydra
import torch
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from aenav.config import CONF_DIR, TrainForecastConfig, register_configs
from aenav.forecast.model import save_forecaster
from aenav.forecast.training import train_forecaster
from aenav.logger import make_logger


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="train_forecast")
def _main(cfg: DictConfig) -> None:
    run: TrainForecastConfig = OmegaConf.to_object(cfg)
    torch.set_num_threads(run.forecast.threads)
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    logger = make_logger(run.logger, run_dir, exp_name="forecast")
    net, metrics = train_forecaster(run.forecast, logger=logger, progress=run.progress)
    save_forecaster(net, run_dir / "forecast.pt", metrics)
    (run_dir / "metrics.json").write_text(json.dumps(metrics, indent=1) + "\n")
    print(json.dumps(metrics))
    print(f"forecaster: {run_dir / 'forecast.pt'}")


def main() -> None:
    register_configs()
    _main()


if __name__ == "__main__":
    main()
