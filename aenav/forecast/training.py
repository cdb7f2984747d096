"""Supervised training of the forecaster: binary cross-entropy against the grids that followed."""

from __future__ import annotations

import time
from typing import Any

import torch
from torch import nn

from aenav.forecast.config import ForecastConfig
from aenav.forecast.data import obstacle_sequences, random_windows, windows
from aenav.forecast.model import ForecastNet

EVAL_SPEEDS = (0.5, 1.0)
"""The held-out sequences' v_max: the moving suites' two speeds."""
RECALL_AT = (0.1, 0.3)
"""Thresholds at which the held-out recall is reported (those of the fallback lever)."""


@torch.no_grad()
def evaluate(net: ForecastNet, config: ForecastConfig, every: int = 4) -> dict[str, float]:
    """Held-out binary cross-entropy per step ahead and speed (sequences from ``config.eval_seed``)."""
    out: dict[str, float] = {}
    loss = nn.BCEWithLogitsLoss()
    was_training = net.training
    net.eval()
    for v_max in EVAL_SPEEDS:
        seq = obstacle_sequences(config, v_max, config.eval_seed, batch=config.eval_sequences)
        ends = torch.arange(0, seq.shape[1] - config.horizon, every)
        rows = torch.arange(seq.shape[0]).repeat_interleave(len(ends))
        x, y = windows(seq, config, rows, ends.repeat(seq.shape[0]))
        logits = torch.cat([net(part) for part in x.split(256)])
        for k in range(config.horizon):
            out[f"bce_v{v_max:g}_k{k + 1}"] = round(loss(logits[:, k], y[:, k]).item(), 5)
        # What the fallback's threshold keeps one step ahead: the share of the cells obstacles do reach
        # that it flags (recall), and how many cells it flags per such cell.
        occupied = y[:, 0] > 0.5
        for tau in RECALL_AT:
            flagged = torch.sigmoid(logits[:, 0]) > tau
            out[f"recall{round(100 * tau):02d}_v{v_max:g}_k1"] = round(
                (flagged & occupied).sum().item() / occupied.sum().item(), 4
            )
            out[f"flagged{round(100 * tau):02d}_v{v_max:g}_k1"] = round(flagged.sum().item() / occupied.sum().item(), 3)
    net.train(was_training)
    return out


def training_seed(config: ForecastConfig, refresh: int, share: int) -> int:
    """The env seed of share ``share`` of the ``refresh``-th training batch: one of its own for every
    (seed, refresh, share), never the held-out ``eval_seed``. A batch's first share keeps the seed
    ``seed·2³² + refresh`` (for seed 0 the one the committed forecaster was trained on); the later shares
    of a speed-mixed batch draw from a range above 2⁶², which no first share reaches
    (:class:`~aenav.forecast.config.ForecastConfig` bounds seed, refreshes and shares)."""
    first = (config.seed << 32) + refresh
    return first if share == 0 else (1 << 62) + (first << 10) + share


def fresh_sequences(config: ForecastConfig, refresh: int, generator: torch.Generator) -> torch.Tensor:
    """The ``refresh``-th batch of training sequences: ``config.speed_mix`` v_max draws in
    [v_max_low, v_max_high], each moving an equal share of ``config.sequences`` maps (the last
    share takes the remainder), each share from an env seed of its own (:func:`training_seed`)."""
    draws = torch.rand(config.speed_mix, generator=generator).tolist()
    shares = [config.sequences // config.speed_mix] * config.speed_mix
    shares[-1] += config.sequences - sum(shares)
    parts = []
    for k, (draw, share) in enumerate(zip(draws, shares, strict=True)):
        v_max = config.v_max_low + draw * (config.v_max_high - config.v_max_low)
        parts.append(obstacle_sequences(config, v_max, training_seed(config, refresh, k), batch=share))
    return torch.cat(parts)


def train_forecaster(config: ForecastConfig, logger=None, progress: bool = False) -> tuple[ForecastNet, dict[str, Any]]:
    """The trained forecaster and its metrics (held-out losses, wall time)."""
    torch.manual_seed(config.seed)
    generator = torch.Generator().manual_seed(config.seed)
    net = ForecastNet(config)
    optimiser = torch.optim.Adam(net.parameters(), lr=config.lr)
    loss_fn = nn.BCEWithLogitsLoss()
    started = time.time()
    sequences = None
    for update in range(config.updates):
        if update % config.refresh_every == 0:  # fresh maps, at fresh v_max draws, from seeds of their own
            sequences = fresh_sequences(config, update // config.refresh_every, generator)
        for group in optimiser.param_groups:
            group["lr"] = config.lr if update < 0.7 * config.updates else config.lr_final
        x, y = random_windows(sequences, config, config.batch_size, generator)
        loss = loss_fn(net(x), y)
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
        if logger is not None and update % 50 == 0:
            logger.log_scalar("train/bce", loss.item(), step=update)
        if progress and update % 500 == 0:
            print(f"update {update}: bce {loss.item():.4f} ({time.time() - started:.0f} s)", flush=True)
    seconds = time.time() - started
    metrics = {"updates": config.updates, "wall_s": round(seconds, 1), **evaluate(net, config)}
    if logger is not None:
        for name, value in metrics.items():
            logger.log_scalar(f"eval/{name}", value, step=config.updates)
    return net.eval(), metrics
