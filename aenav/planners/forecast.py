"""``forecast``: the tracked planner ranking its search's nodes by a learned forecast as well.

The sound bound (:mod:`aenav.shield.tracked`) says where obstacles *can* be; when it leaves no
branch that survives the search's horizon, the planner still has to choose among steps that it
cannot prove safe, and that choice is where nearly every collision at 1 m/s comes from. The
forecaster (:mod:`aenav.forecast`, learned from the task's own obstacle dynamics) says where they
*probably* are: each node reached at depth d pays ``weight`` metres times the forecast probability
that its cell is occupied one step later, when the robot's next step leaves from it. The bound
still decides which branches survive; the forecast only ranks them.
"""

from __future__ import annotations

from pathlib import Path

import torch

from aenav.forecast import ForecastNet, load_forecaster
from aenav.planners.predictive import TrackedPlanner
from aenav.shield.history import GridHistory
from aenav.task.config import check_real
from aenav.task.window import window_around

WEIGHT = 2.0
"""Metres of cost-to-go per unit of forecast probability: of 2 and 4, the one ahead at both speeds
on training-like episodes (``sota_runs/navigation/levers/forecast/``), never the evaluation suites."""


class ForecastPlanner(TrackedPlanner):
    """Policy-API planner: ``act(grid, position, target) -> heading``; the forecaster runs on the
    grids it remembers, batched over robots, at every step where their obstacles move."""

    name = "forecast"

    def __init__(self, forecaster: ForecastNet, weight: float = WEIGHT, **kwargs) -> None:
        check_real("weight", weight, positive=False)
        config = forecaster.config
        kwargs.setdefault("depth", max(8, config.depth))
        if kwargs["depth"] < config.depth:
            raise ValueError(f"depth ({kwargs['depth']}) must hold the forecaster's {config.depth} grids")
        super().__init__(**kwargs)
        if config.horizon < self.horizon:
            raise ValueError(f"the forecaster looks {config.horizon} steps ahead, the search {self.horizon}")
        self.forecaster, self.weight = forecaster.eval(), float(weight)

    @classmethod
    def load(cls, path: str | Path, device: str | torch.device = "cpu", **kwargs) -> ForecastPlanner:
        """From a ``forecast.pt`` (or the run dir holding one): what ``--policy forecast:PATH`` builds."""
        return cls(load_forecaster(path, device), **kwargs)

    def probabilities(self, history: GridHistory) -> torch.Tensor:
        """``[B, horizon, N, N]``: the forecast from ``history``'s grids (missing ones not seen)."""
        depth = self.forecaster.config.depth
        frames = history.frames[-depth:]
        frames = [torch.zeros_like(frames[-1])] * (depth - len(frames)) + frames
        return self.forecaster.probabilities(torch.stack(frames, 1), history.seen)

    def _risk(self, history: GridHistory, blocked: list[torch.Tensor], moving: torch.Tensor, cell: float):
        bound = super()._risk(history, blocked, moving, cell)
        if self.weight == 0:
            return bound
        ahead = self.probabilities(history)
        last = ahead.shape[1] - 1

        def penalty(depth: int, points: torch.Tensor, rows: torch.Tensor) -> torch.Tensor:
            later = ahead[:, min(depth + 1, last)]
            own = window_around(later, points, 1, cell, outside=1.0, grid_index=rows).flatten(1)[:, 0]
            out = self.weight * own * moving[rows]
            return out if bound is None else out + bound(depth, points, rows)

        return penalty
