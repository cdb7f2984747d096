"""The forecaster: a small dilated CNN from the last grids to per-cell occupancy logits ahead."""

from __future__ import annotations

import os
from dataclasses import asdict
from pathlib import Path
from typing import Any

import torch
from torch import nn

from aenav.forecast.config import ForecastConfig

FORMAT = "aenav.forecast"
VERSION = 1


def forecast_inputs(frames: torch.Tensor, seen: torch.Tensor) -> torch.Tensor:
    """``[B, 2·D + 1, N, N]``: the ``D`` frames ``[B, D, N, N]`` (oldest first) where they belong to
    the episode (the last ``seen`` ``[B]`` of them; earlier ones are zeroed), one constant plane per
    frame saying which do, and a plane of ones (the zero padding beyond it marks the border, where
    obstacles reflect)."""
    batch, depth, n, _ = frames.shape
    valid = torch.arange(depth, device=frames.device) >= depth - seen.clamp(max=depth)[:, None]
    planes = valid[:, :, None, None].to(frames.dtype).expand(batch, depth, n, n)
    ones = torch.ones(batch, 1, n, n, dtype=frames.dtype, device=frames.device)
    return torch.cat(((frames > 0.5).to(frames.dtype) * planes, planes, ones), 1)


class ForecastNet(nn.Module):
    """Per cell, the logit of an obstacle occupying it k = 1..horizon steps after the newest grid."""

    def __init__(self, config: ForecastConfig) -> None:
        super().__init__()
        self.config = config
        self.metrics: dict[str, Any] = {}
        """What its training measured (held-out losses, wall time), as saved with it."""
        layers: list[nn.Module] = []
        width = 2 * config.depth + 1
        for d in config.dilations:
            layers += [nn.Conv2d(width, config.channels, 3, padding=d, dilation=d), nn.ReLU()]
            width = config.channels
        layers.append(nn.Conv2d(width, config.horizon, 1))
        self.net = nn.Sequential(*layers)

    def forward(self, inputs: torch.Tensor) -> torch.Tensor:
        return self.net(inputs)

    @torch.no_grad()
    def probabilities(self, frames: torch.Tensor, seen: torch.Tensor) -> torch.Tensor:
        """``[B, horizon, N, N]`` occupancy probabilities from frames ``[B, D, N, N]`` and ``seen`` ``[B]``."""
        return torch.sigmoid(self(forecast_inputs(frames, seen)))


def save_forecaster(net: ForecastNet, path: str | Path, metrics: dict[str, Any] | None = None) -> Path:
    """Write ``forecast.pt`` whole or not at all (a temporary file, then a rename)."""
    path = Path(path)
    payload = {"format": FORMAT, "version": VERSION, "config": asdict(net.config),
               "state_dict": net.state_dict(), "metrics": metrics or {}}  # fmt: skip
    partial = path.with_name(path.name + ".partial")
    torch.save(payload, partial)
    os.replace(partial, path)
    return path


def load_forecaster(path: str | Path, device: str | torch.device = "cpu") -> ForecastNet:
    """The forecaster saved at ``path`` (a ``forecast.pt`` or the run dir holding one), in eval mode."""
    path = Path(path)
    if path.is_dir():
        path = path / "forecast.pt"
    if not path.is_file():
        raise FileNotFoundError(f"no forecaster at {path}")
    payload = torch.load(path, map_location=device, weights_only=False)
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise ValueError(f"{path} is not an aenav forecaster (train one with `aenav train-forecast`)")
    if payload.get("version") != VERSION:
        raise ValueError(f"{path} is forecaster format version {payload.get('version')}, this aenav reads {VERSION}")
    net = ForecastNet(ForecastConfig(**payload["config"]))
    net.load_state_dict(payload["state_dict"])
    net.metrics = payload.get("metrics", {})
    return net.to(device).eval()
