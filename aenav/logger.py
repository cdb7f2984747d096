"""The project's metric loggers (config group ``logger``): TorchRL's own CSV and wandb
loggers, wandb offline by default so that runs need no network and no API key
(``wandb sync <run dir>/wandb/offline-run-*`` uploads them later)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

LOGGER_KINDS = ("csv", "wandb", "none")


@dataclass
class LoggerConfig:
    kind: str = "csv"
    project: str = "aenav"
    mode: str = "offline"
    """wandb's mode: ``offline`` (default), ``online`` or ``disabled``."""

    def __post_init__(self) -> None:
        if self.kind not in LOGGER_KINDS:
            raise ValueError(f"logger.kind must be one of {LOGGER_KINDS}, got {self.kind!r}")
        if self.mode not in ("offline", "online", "disabled"):
            raise ValueError(f"logger.mode must be offline, online or disabled, got {self.mode!r}")


class NullLogger:
    """Drops everything (``logger=none``)."""

    def log_scalar(self, name: str, value: float, step: int | None = None) -> None:
        pass

    def log_hparams(self, cfg) -> None:
        pass


def make_logger(cfg: LoggerConfig, run_dir: str | Path, exp_name: str):
    """A TorchRL ``Logger`` writing under ``run_dir`` (or a :class:`NullLogger`)."""
    run_dir = Path(run_dir)
    if cfg.kind == "none":
        return NullLogger()
    if cfg.kind == "csv":
        from torchrl.record.loggers import CSVLogger

        return CSVLogger(exp_name=exp_name, log_dir=str(run_dir / "csv"))
    from torchrl.record.loggers import WandbLogger

    # mode= goes straight to wandb.init: TorchRL's offline=True alone misbehaves when wandb
    # was already set up in the process.
    return WandbLogger(
        exp_name=exp_name,
        offline=cfg.mode == "offline",
        save_dir=str(run_dir),
        project=cfg.project,
        mode=cfg.mode,
        log_env_packages=False,
    )
