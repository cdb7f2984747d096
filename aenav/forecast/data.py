"""Supervision from the task core itself: obstacle sequences of TASK.md's dynamics, cut into
(last ``depth`` grids, next ``horizon`` grids) pairs. The robot plays no part (it stands still;
its episode's end does not stop the obstacles), so every grid is one the planner could see."""

from __future__ import annotations

import torch

from aenav.forecast.config import ForecastConfig
from aenav.forecast.model import forecast_inputs
from aenav.task import NavConfig, NavTask


def obstacle_sequences(config: ForecastConfig, v_max: float, seed: int, batch: int | None = None) -> torch.Tensor:
    """``[B, T + 1, N, N]``: the grids of ``batch`` fresh moving maps (``config.map_kind``, speeds up
    to ``v_max``) over ``config.sequence_steps`` steps, from env seed ``seed``."""
    batch = config.sequences if batch is None else batch
    task = NavTask(NavConfig(grid_size=config.grid_size, moving=True, v_max=v_max, map_kind=config.map_kind), seed=seed)
    state = task.reset(batch)
    grids = [state.grid]
    still = torch.zeros(batch)
    for _ in range(config.sequence_steps):
        state, _ = task.step(state, still)
        grids.append(state.grid)
    return torch.stack(grids, 1)


def windows(sequences: torch.Tensor, config: ForecastConfig, rows: torch.Tensor, ends: torch.Tensor):
    """Network inputs and targets ``[P, horizon, N, N]`` for sequence ``rows[p]`` seen up to its grid
    ``ends[p]``: grids before the sequence's first are not seen (an episode's first steps)."""
    offsets = torch.arange(-config.depth + 1, 1)
    index = ends[:, None] + offsets
    frames = sequences[rows[:, None], index.clamp(min=0)]
    target = sequences[rows[:, None], ends[:, None] + torch.arange(1, config.horizon + 1)]
    return forecast_inputs(frames, ends + 1), target


def random_windows(sequences: torch.Tensor, config: ForecastConfig, count: int, generator: torch.Generator):
    rows = torch.randint(sequences.shape[0], (count,), generator=generator)
    ends = torch.randint(0, sequences.shape[1] - config.horizon, (count,), generator=generator)
    return windows(sequences, config, rows, ends)
