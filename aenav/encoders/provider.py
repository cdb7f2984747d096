"""Which autoencoder a run uses, said out loud: the checkpoint its config names, else a
cached one made by the same config, else a freshly trained one. A matching checkpoint
is never retrained; a named checkpoint that does not match is an error, not a retrain."""

from __future__ import annotations

from pathlib import Path

from aenav import artifacts
from aenav.encoders.checkpoint import AECheckpoint, load_checkpoint, save_checkpoint
from aenav.encoders.config import AEConfig, ObsConfig
from aenav.encoders.dataset import make_dataset
from aenav.encoders.quality import quality_report, write_report
from aenav.encoders.training import train_autoencoder
from aenav.task import NavConfig

COMMITTED = "autoencoder/{kind}/ae.pt"
"""Checkpoints committed with the repository, under ``sota_runs/`` (see :mod:`aenav.artifacts`)."""


class MissingAutoencoder(FileNotFoundError):
    """No checkpoint for the run's ``ae`` config, and ``ae.train_missing`` is off: the message says how to get one."""


def cache_path(cfg: AEConfig) -> Path:
    """Where a checkpoint made by ``cfg`` is kept: one file per training identity."""
    return Path(cfg.cache_dir) / f"{cfg.kind}-{cfg.grid_size}-{cfg.fingerprint()}.pt"


def train_and_save(
    cfg: AEConfig, nav: NavConfig, run_dir: str | Path, *, logger=None, device: str = "cpu", progress: bool = True
) -> tuple[AECheckpoint, str]:
    """Train ``cfg``'s autoencoder, write the quality report and the checkpoint (run dir and cache)."""
    run_dir = Path(run_dir)
    data = make_dataset(cfg, nav)
    result = train_autoencoder(cfg, data, logger=logger, device=device, progress=progress)
    report = quality_report(result.model, data)
    report.update(
        train_mse_curve=result.train_mse, test_mse_curve=result.test_mse,
        train_seconds=result.seconds, samples_per_s=result.samples_per_s,
    )  # fmt: skip
    text = write_report(report, run_dir, f"ae={cfg.kind}, {cfg.input_shape[0]}×{cfg.input_shape[1]} → {cfg.code_size}")
    save_checkpoint(run_dir / "ae.pt", result.model, cfg, report)
    path = save_checkpoint(cache_path(cfg), result.model, cfg, report)
    return AECheckpoint(result.model, cfg.identity(), report, path), text


def resolve_autoencoder(
    obs: ObsConfig, cfg: AEConfig, nav: NavConfig, run_dir: str | Path, *, logger=None, device: str = "cpu", say=print
) -> AECheckpoint | None:
    """The autoencoder ``cfg`` that ``obs`` reads, on ``nav``'s grid (``None`` for ``obs=raw`` / ``obs=local``)."""
    if not obs.encoded:
        return None
    obs.check_autoencoder(cfg)
    if cfg.grid_size != nav.grid_size:
        raise ValueError(f"ae.grid_size={cfg.grid_size} does not match env.grid_size={nav.grid_size}")
    if cfg.checkpoint:
        checkpoint = load_checkpoint(cfg.checkpoint)
        checkpoint.check_compatible(nav.grid_size, cfg)
        say(f"autoencoder: using {cfg.checkpoint} (named by ae.checkpoint)")
        return checkpoint
    cached = cache_path(cfg)
    if cached.is_file():
        checkpoint = load_checkpoint(cached)
        checkpoint.check_matches(grid_size=nav.grid_size, ae=cfg)
        say(f"autoencoder: using {cached} (made by this ae config)")
        return checkpoint
    root = artifacts.sota_runs()
    committed = None if root is None else root / COMMITTED.format(kind=cfg.kind)
    if committed is not None and committed.is_file():
        checkpoint = load_checkpoint(committed)
        if checkpoint.config == cfg.identity():
            say(f"autoencoder: using the committed {committed} (made by this ae config)")
            return checkpoint
    missing = (f"no autoencoder checkpoint made by this ae config: {cached} is missing, and none is committed in "
               f"{artifacts.where()}")  # fmt: skip
    if not cfg.train_missing:
        raise MissingAutoencoder(
            f"{missing}. Make one with `aenav train-ae ae={cfg.kind} [the same ae.* overrides]` (it is cached there "
            f"for every later run), name one with ae.checkpoint=PATH, or add ae.train_missing=true to train it "
            f"first in this run"
        )
    say(f"autoencoder: {missing} (or name one with ae.checkpoint=PATH); ae.train_missing=true: training one now")
    checkpoint, report = train_and_save(cfg, nav, run_dir, logger=logger, device=device)
    say(report)
    return checkpoint
