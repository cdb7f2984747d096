"""Typed Hydra configs: the schemas of ``conf/``, registered in Hydra's ConfigStore.

Each YAML under ``conf/`` is merged onto one of these dataclasses, so an unknown
key or a value of the wrong type fails when the config is composed, naming the
key; impossible values fail when the dataclass is built (``OmegaConf.to_object``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

from hydra.core.config_store import ConfigStore

from aenav.agents.config import AgentConfig
from aenav.encoders.config import AEConfig, ObsConfig
from aenav.envs.config import EnvConfig, check_field_readers
from aenav.forecast.config import ForecastConfig
from aenav.logger import LoggerConfig
from aenav.task import NavConfig
from aenav.training.config import ConvergenceConfig, LoopConfig

CONF_DIR = str(Path(__file__).resolve().parent / "conf")
"""The configs, shipped in the package: ``aenav/conf`` is the top-level ``conf/`` (a link in the
checkout, a copy in the wheel), so ``python train.py`` and an installed ``aenav train`` read the same files."""


@dataclass
class DemoConfig:
    """``python -m aenav.demo``: roll a baseline out on random maps and draw it."""

    env: NavConfig = field(default_factory=NavConfig)
    episodes: int = 256
    seed: int = 0
    device: str = "cpu"
    threads: int = 2
    panels: int = 9


@dataclass
class TrainAEConfig:
    """``python -m aenav.encoders.train``: train an autoencoder alone."""

    ae: AEConfig = field(default_factory=AEConfig)
    logger: LoggerConfig = field(default_factory=LoggerConfig)
    device: str = "cpu"
    progress: bool = True


@dataclass
class TrainForecastConfig:
    """``python -m aenav.forecast.train``: train the obstacle forecaster alone."""

    forecast: ForecastConfig = field(default_factory=ForecastConfig)
    logger: LoggerConfig = field(default_factory=LoggerConfig)
    progress: bool = True


@dataclass
class TrainConfig:
    """``python train.py``: train an agent (groups ``env``, ``obs``, ``ae``, ``agent``, ``logger``)."""

    env: EnvConfig = field(default_factory=EnvConfig)
    """The task and the agent's action and training reward in it."""
    obs: ObsConfig = field(default_factory=ObsConfig)
    """What the agent sees."""
    ae: AEConfig = field(default_factory=AEConfig)
    """The autoencoder that ``obs=paper`` / ``obs=ego`` reads (unused by the raw observations)."""
    agent: AgentConfig = field(default_factory=AgentConfig)
    logger: LoggerConfig = field(default_factory=LoggerConfig)
    train: LoopConfig = field(default_factory=LoopConfig)
    convergence: ConvergenceConfig = field(default_factory=ConvergenceConfig)
    seed: int = 0
    device: str = "cpu"
    progress: bool = True
    resume: Optional[str] = None
    """A training checkpoint (``<run dir>/checkpoint.pt``, or the run dir) to go on from."""

    def __post_init__(self) -> None:
        self.obs.check_autoencoder(self.ae)
        check_field_readers(self.env.action, self.env.reward, self.obs)


def register_configs() -> None:
    cs = ConfigStore.instance()
    cs.store(name="demo_schema", node=DemoConfig)
    cs.store(name="train_ae_schema", node=TrainAEConfig)
    cs.store(name="train_forecast_schema", node=TrainForecastConfig)
    cs.store(name="train_schema", node=TrainConfig)
