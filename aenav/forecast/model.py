"""The forecaster: a small dilated CNN from the last grids to per-cell occupancy logits ahead."""

from __future__ import annotations

from dataclasses import asdict
from pathlib import Path
from typing import Any

import torch
from torch import nn

from aenav.forecast.config import ForecastConfig
from aenav.io import atomic_torch_save, load_versioned

FORMAT = "aenav.forecast"
VERSION = 1


def forecast_inputs(frames: torch.Tensor, seen: torch.Tensor, *, channels_last: bool = False) -> torch.Tensor:
    """``[B, 2·D + 1, N, N]``: the ``D`` frames ``[B, D, N, N]`` (oldest first) where they belong to
    the episode (the last ``seen`` ``[B]`` of them; earlier ones are zeroed), one constant plane per
    frame saying which do, and a plane of ones (the zero padding beyond it marks the border, where
    obstacles reflect). ``channels_last``: laid out so in memory, as the convolutions read them at
    inference, written there at once (not made and then copied)."""
    batch, depth, n, _ = frames.shape
    valid = torch.arange(depth, device=frames.device) >= depth - seen.clamp(max=depth)[:, None]
    layout = torch.channels_last if channels_last else torch.contiguous_format
    out = torch.empty(batch, 2 * depth + 1, n, n, dtype=frames.dtype, device=frames.device, memory_format=layout)
    torch.gt(frames, 0.5, out=out[:, :depth]).mul_(valid[:, :, None, None])  # no bool made and copied in
    out[:, depth : 2 * depth] = valid[:, :, None, None]
    out[:, 2 * depth] = 1
    return out


class ForecastNet(nn.Module):
    """Per cell, the logit of an obstacle occupying it k = 1..horizon steps after the newest grid."""

    def __init__(self, config: ForecastConfig) -> None:
        super().__init__()
        self.config = config
        self.metrics: dict[str, Any] = {}
        """What its training measured (held-out losses, wall time), as saved with it."""
        layers: list[nn.Module] = []
        width = 2 * config.depth + 1 + config.velocity_bank**2
        if config.velocity_bank:
            self.register_buffer("bank_index", velocity_bank_index(config), persistent=False)
        for d in config.dilations:
            layers += [nn.Conv2d(width, config.channels, 3, padding=d, dilation=d), nn.ReLU()]
            width = config.channels
        layers.append(nn.Conv2d(width, config.horizon, 1))
        self.net = nn.Sequential(*layers)

    def forward(self, inputs: torch.Tensor) -> torch.Tensor:
        return self.net(self.features(inputs))

    def features(self, inputs: torch.Tensor) -> torch.Tensor:
        """What the convolutions read: the inputs, and the motion evidence where there is a velocity bank."""
        if self.config.velocity_bank:
            inputs = torch.cat((inputs, self.motion_evidence(inputs)), 1)
        return inputs

    def motion_evidence(self, inputs: torch.Tensor) -> torch.Tensor:
        """``[B, V², N, N]``: per cell and candidate velocity v, the share of the older seen grids
        that are occupied where an obstacle now in that cell would have been, ``round(j·v)`` cells
        back, j grids ago. A real obstacle's own velocity scores 1 (outside reflections); a cell's
        chance clutter scores the obstacles' density. It puts the motion hypotheses that the CNN's
        small kernels would have to assemble from 8 grids next to each cell, at the cost of gathers."""
        depth, n = self.config.depth, inputs.shape[-1]
        if n != self.config.grid_size:
            raise ValueError(f"this forecaster's velocity bank is for {self.config.grid_size}×{self.config.grid_size} "
                             f"grids (forecast.grid_size), got {n}×{n}")  # fmt: skip
        reach = depth - 1
        older = torch.nn.functional.pad(inputs[:, : depth - 1].flip(1), (reach, reach, reach, reach))  # j = 1..D-1
        flat = older.flatten(2)  # [B, D-1, (N + 2R)²]
        index = self.bank_index  # [D-1, V², N²]: where each cell's obstacle was j grids ago, per velocity
        hits = flat.gather(2, index.flatten(1).expand(flat.shape[0], -1, -1)).view(flat.shape[0], *index.shape)
        seen = inputs[:, depth : 2 * depth - 1, 0, 0].flip(1)  # [B, D-1]: which older grids belong to the episode
        share = (hits * seen[:, :, None, None]).sum(1) / seen.sum(1).clamp(min=1)[:, None, None]
        return share.view(inputs.shape[0], -1, n, n)

    @torch.no_grad()
    def probabilities(self, frames: torch.Tensor, seen: torch.Tensor) -> torch.Tensor:
        """``[B, horizon, N, N]`` occupancy probabilities from frames ``[B, D, N, N]`` and ``seen`` ``[B]``
        (channels last: on CPU the dilated convolutions run about twice as fast so, to float rounding)."""
        inputs = forecast_inputs(frames, seen, channels_last=True)
        return torch.sigmoid(self(inputs)).contiguous()

    @torch.no_grad()
    def probabilities_around(self, frames: torch.Tensor, seen: torch.Tensor, centre: torch.Tensor,
                             radius: int) -> torch.Tensor:  # fmt: skip
        """``[B, horizon, S, S]``, S = 2·radius + 1: :meth:`probabilities` at the cells within ``radius`` of
        each robot's cell ``centre`` ``[B, 2]`` (row, column), 0 beyond the map. Each convolution runs
        unpadded on the window that the next one needs, its cells beyond the map zeroed as the whole
        grid's padding zeroes them: the same sums at a fraction of the cells (the search reads the
        forecast only a few cells around each robot). Without a velocity bank, each input plane is a
        function of its own cell, so the inputs are made from the window's frames alone: the same
        convolutions' inputs, at the window's cells instead of the map's. The batch runs in one pass, not
        cut into smaller ones: the convolutions round by batch size, so cut, the decisions would change."""
        n = frames.shape[-1]
        margin = sum(_half_width(m) for m in self.net if isinstance(m, nn.Conv2d))
        origin = centre - radius - margin  # the map cell of the window's first cell, per robot
        side = 2 * (radius + margin) + 1
        inside = _inside(origin, side, n, frames.dtype)  # every layer's window is this one, shrunk
        x = _zero_beyond(self._window_features(frames, seen, origin, side), inside, 0)
        shrunk = 0
        for layer in self.net:
            if isinstance(layer, nn.Conv2d):
                x = nn.functional.conv2d(x, layer.weight, layer.bias, dilation=layer.dilation)
                shrunk += _half_width(layer)
            else:  # in place where it can: these windows are fresh, and large in a batch
                x = _zero_beyond(x.relu_() if isinstance(layer, nn.ReLU) else layer(x), inside, shrunk)
        return _zero_beyond(torch.sigmoid(x), inside, shrunk)

    def _window_features(self, frames: torch.Tensor, seen: torch.Tensor, origin: torch.Tensor, side: int
                         ) -> torch.Tensor:  # fmt: skip
        """:meth:`features` at each robot's window of ``side`` cells from ``origin`` (channels last), cells
        beyond the map not zeroed yet."""
        if self.config.velocity_bank:  # its motion evidence reads cells beyond the window: made on the whole grid
            return self._whole_map_features(frames, seen, origin, side)
        return forecast_inputs(_crop(frames, origin, side), seen, channels_last=True)

    def _whole_map_features(self, frames: torch.Tensor, seen: torch.Tensor, origin: torch.Tensor, side: int
                            ) -> torch.Tensor:  # fmt: skip
        """:meth:`_window_features` made on the whole map, then cut (``sota_runs/benchmarks/passes/`` times
        the window's path against this one)."""
        return _crop(self.features(forecast_inputs(frames, seen)), origin, side)


def _half_width(conv: nn.Conv2d) -> int:
    """Cells that a (same-padded) convolution reads beyond its output on each side."""
    return conv.dilation[0] * (conv.kernel_size[0] // 2)


def _crop(x: torch.Tensor, origin: torch.Tensor, side: int) -> torch.Tensor:
    """``[B, C, side, side]`` (channels last) of ``x`` ``[B, C, N, N]`` from each robot's ``origin`` cell
    (the map's nearest cell beyond it: :func:`_zero_beyond` zeroes those)."""
    n, steps = x.shape[-1], torch.arange(side, device=x.device)
    rows, cols = ((origin[:, i, None] + steps).clamp(0, n - 1) for i in (0, 1))
    batch = torch.arange(x.shape[0], device=x.device)[:, None, None]
    return x.permute(0, 2, 3, 1)[batch, rows[:, :, None], cols[:, None, :]].permute(0, 3, 1, 2)


def _inside(origin: torch.Tensor, side: int, n: int, dtype: torch.dtype) -> torch.Tensor:
    """``[B, side, side, 1]``: 1 where the cell of window b (from map cell ``origin[b]``) lies on the map, else 0."""
    cells = origin[:, :, None] + torch.arange(side, device=origin.device)  # [B, 2, side]
    inside = (cells >= 0) & (cells < n)
    return (inside[:, 0, :, None] & inside[:, 1, None, :]).unsqueeze(-1).to(dtype)


def _zero_beyond(x: torch.Tensor, inside: torch.Tensor, shrunk: int) -> torch.Tensor:
    """``x`` ``[B, C, S, S]`` (channels last), the window of :func:`_inside` less ``shrunk`` cells on each side, its
    cells beyond the map zeroed in place (a broadcast over the contiguous channels)."""
    size = x.shape[-1]
    x.permute(0, 2, 3, 1).mul_(inside[:, shrunk : shrunk + size, shrunk : shrunk + size])
    return x


def velocity_bank_index(config: ForecastConfig) -> torch.Tensor:
    """``[D-1, V², N²]``: for grid j + 1 back, velocity v (V per axis, evenly over [-1, 1] cells per
    step) and cell c, the flat index of cell ``c - round(j·v)`` in the grid padded by D - 1 cells."""
    n, reach, v = config.grid_size, config.depth - 1, config.velocity_bank
    speeds = torch.linspace(-1.0, 1.0, v)
    vy, vx = (a.flatten() for a in torch.meshgrid(speeds, speeds, indexing="ij"))  # [V²]
    back = torch.arange(1, config.depth, dtype=torch.float32)[:, None]  # [D-1, 1]
    dy, dx = torch.round(back * vy).long(), torch.round(back * vx).long()  # [D-1, V²]
    rows, cols = torch.meshgrid(torch.arange(n), torch.arange(n), indexing="ij")
    r = rows.flatten()[None, None] - dy[..., None] + reach
    c = cols.flatten()[None, None] - dx[..., None] + reach
    return r * (n + 2 * reach) + c


def save_forecaster(net: ForecastNet, path: str | Path, metrics: dict[str, Any] | None = None) -> Path:
    """Write ``forecast.pt`` whole or not at all (:func:`aenav.io.atomic_torch_save`)."""
    payload = {"format": FORMAT, "version": VERSION, "config": asdict(net.config),
               "state_dict": net.state_dict(), "metrics": metrics or {}}  # fmt: skip
    return atomic_torch_save(payload, path)


def load_forecaster(path: str | Path, device: str | torch.device = "cpu") -> ForecastNet:
    """The forecaster saved at ``path`` (a ``forecast.pt`` or the run dir holding one), in eval mode."""
    payload, _ = load_versioned(path, file_name="forecast.pt", fmt=FORMAT, version=VERSION, what="forecaster")
    net = ForecastNet(ForecastConfig(**payload["config"]))
    net.load_state_dict(payload["state_dict"])
    net.metrics = payload.get("metrics", {})
    return net.to(device).eval()
