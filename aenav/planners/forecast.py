"""``forecast``: the tracked planner ranking its search's nodes by a learned forecast as well.

The sound bound (:mod:`aenav.shield.tracked`) says where obstacles *can* be; when it leaves no
branch that survives the search's horizon, the planner still has to choose among steps that it
cannot prove safe, and that choice is where nearly every collision at 1 m/s comes from. The
forecaster (:mod:`aenav.forecast`, learned from the task's own obstacle dynamics) says where they
*probably* are: each node reached at depth d pays ``weight`` metres times the forecast probability
that its cell is occupied one step later, when the robot's next step leaves from it. The bound
still decides which branches survive; the forecast only ranks them. Where it boxes a robot in (no
branch survives the horizon), the search runs again with the bound's risk four times as heavy, as
``predictive_boxed``'s does (:data:`BOXED_SCALE`).
"""

from __future__ import annotations

from pathlib import Path

import torch

from aenav.forecast import ForecastNet, load_forecaster
from aenav.planners.predictive import TrackedPlanner, boxed_rows
from aenav.shield.history import GridHistory, reach_in_cells
from aenav.task.config import check_real
from aenav.task.window import paste_around, value_at

STATIC_HORIZON = 1
"""Steps of the search where a robot's grid has settled (``PredictivePlanner(static_horizon=)``): there the
forecast reads nothing and the distance field routes, and one step down it solved every episode that three did on
the generators' static maps (the paper's scatter, rooms, mazes; ``sota_runs/navigation/levers/static_horizon/``),
at a fraction of the decision time. The classical tracked planners keep three steps there."""

BOXED_SCALE = 4.0
"""The second search of the robots the bound boxes in (``PredictivePlanner(boxed_scale=)``): the bound's risk four
times as heavy there, as ``predictive_boxed`` weighs it. On 10,000 training-like episodes per speed it lifted the
configuration at 1 m/s by 0.14 points alone and 0.19 behind the shield, to ``predictive_boxed``'s level
(``sota_runs/navigation/levers/boxed_many/``), and with the narrow forecaster it kept that
(``levers/narrow_boxed/``)."""

WEIGHT = 1.0
"""Metres of cost-to-go per unit of forecast probability, chosen on training-like episodes, never the
evaluation suites: of 2 and 4, 2 was ahead at both speeds (``sota_runs/navigation/levers/forecast/``);
once the tracks were carried, 1 was ahead of 2 at both speeds and of 0.5 in the mean over them
(``sota_runs/navigation/levers/forecast_carry/``)."""


class ForecastPlanner(TrackedPlanner):
    """Policy-API planner: ``act(grid, position, target) -> heading``; the forecaster runs on the
    grids it remembers, batched over robots, at every step where their obstacles move."""

    name = "forecast"

    def __init__(self, forecaster: ForecastNet, weight: float = WEIGHT, fallback: float | None = None,
                 sound_steps: int = 0, boxed_weight: float | None = None, **kwargs) -> None:  # fmt: skip
        check_real("weight", weight, positive=False)
        if boxed_weight is not None:
            check_real("boxed_weight", boxed_weight, positive=False)
        if fallback is not None and not (isinstance(fallback, (int, float)) and 0 < fallback < 1):
            raise ValueError(f"fallback must be a probability in (0, 1) or None, got {fallback!r}")
        config = forecaster.config
        kwargs.setdefault("depth", max(8, config.depth))
        kwargs.setdefault("static_horizon", STATIC_HORIZON)
        kwargs.setdefault("boxed_scale", BOXED_SCALE)
        if kwargs["depth"] < config.depth:
            raise ValueError(f"depth ({kwargs['depth']}) must hold the forecaster's {config.depth} grids")
        super().__init__(**kwargs)
        if config.horizon < self.horizon:
            raise ValueError(f"the forecaster looks {config.horizon} steps ahead, the search {self.horizon}")
        self.forecaster, self.weight = forecaster.eval(), float(weight)
        self.boxed_weight = self.weight if boxed_weight is None else float(boxed_weight)
        """The forecast's weight in the second search of the robots the bound boxes in (``boxed_scale``;
        None: ``weight``, as elsewhere; ``levers/boxed/``)."""
        if not (isinstance(sound_steps, int) and 0 <= sound_steps < self.horizon):
            raise ValueError(
                f"sound_steps must be an int in [0, {self.horizon}) (the search's horizon), got {sound_steps!r}"
            )
        self.fallback, self.sound_steps = fallback, sound_steps
        """Where the bound boxes a robot in (no branch survives the horizon, some first step does),
        search again against the *likely* occupancy, the bound's cells forecast above this
        probability, and take that heading where its branch survives deeper (None: never; unsound
        by design: it trusts the forecast exactly where the bound cannot help). Its first
        ``sound_steps`` steps still avoid the whole bound: the box is always a few steps deep
        (some first step survives it), so the robot's next step can stay provably safe."""
        self._ahead: torch.Tensor | None = None

    @classmethod
    def load(cls, path: str | Path, device: str | torch.device = "cpu", **kwargs) -> ForecastPlanner:
        """From a ``forecast.pt`` (or the run dir holding one): what ``--policy forecast:PATH`` builds."""
        return cls(load_forecaster(path, device), **kwargs)

    def probabilities(self, history: GridHistory) -> torch.Tensor:
        """``[B, horizon, N, N]``: the forecast from ``history``'s grids, on the whole map."""
        return self.forecaster.probabilities(self._frames(history), history.seen)

    def _frames(self, history: GridHistory) -> torch.Tensor:
        """``[B, D, N, N]``: the forecaster's grids from ``history`` (those not seen yet: empty)."""
        depth = self.forecaster.config.depth
        frames = history.frames[-depth:]
        return torch.stack([torch.zeros_like(frames[-1])] * (depth - len(frames)) + frames, 1)

    def ahead(self, history: GridHistory, rows: torch.Tensor, position: torch.Tensor) -> torch.Tensor:
        """``[R, horizon, N, N]``: what the search reads for the robots ``rows`` (indices into the
        batch of ``history``, at ``position`` ``[R, 2]``): the forecast from their grids alone, within
        the search's reach of each robot's cell (0 beyond: no node or bound of the search lies there)."""
        part = history.subset(rows)
        n = part.frames[-1].shape[-1]
        cell = self._task(n).config.cell_size
        reach = reach_in_cells(self.horizon, self.step_size, cell)
        centre = (position / cell).floor().long().clamp(0, n - 1).flip(-1)  # (row, column), as the bounds'
        window = self.forecaster.probabilities_around(self._frames(part), part.seen, centre, reach)
        return paste_around(window, centre, reach, n)

    def _plan(self, history: GridHistory, moving: torch.Tensor, grid: torch.Tensor, position: torch.Tensor,
              target: torch.Tensor, field) -> torch.Tensor:  # fmt: skip
        self._ahead = None
        if moving.any() and (self.weight > 0 or self.boxed_weight > 0 or self.fallback is not None):
            # Only robots whose obstacles move read the forecast: the network runs on their grids alone.
            rows = moving.nonzero().squeeze(1)
            ahead = self.ahead(history, rows, position[rows])
            self._ahead = ahead.new_zeros((len(moving), *ahead.shape[1:])).index_copy_(0, rows, ahead)
        return super()._plan(history, moving, grid, position, target, field)

    def _risk(self, history: GridHistory, blocked: list[torch.Tensor], moving: torch.Tensor, cell: float,
              scale: float = 1.0, boxed: bool = False):  # fmt: skip
        bound = super()._risk(history, blocked, moving, cell, scale, boxed)
        weight = self.boxed_weight if boxed else self.weight
        if weight == 0:
            return bound
        ahead = self._ahead
        steps = ahead.shape[1]

        def penalty(depth: int, points: torch.Tensor, rows: torch.Tensor) -> torch.Tensor:
            own = value_at(ahead, points, cell, outside=1.0, grid_index=rows * steps + min(depth + 1, steps - 1))
            out = weight * own * moving[rows]
            return out if bound is None else out + bound(depth, points, rows)

        return penalty

    def _boxed_in(self, task, position, target, blocked, cost, penalty, heading, survived, moving) -> None:
        if self.fallback is None:
            return
        rows = boxed_rows(moving, survived, len(blocked))
        if rows.numel() == 0:
            return
        likely = [b[rows] if k < self.sound_steps else b[rows] * (self._ahead[rows, k] > self.fallback)
                  for k, b in enumerate(blocked)]  # fmt: skip
        again, deeper = self._search_rows(task, position, target, rows, likely, cost, penalty)
        better = deeper > survived[rows]
        heading[rows[better]] = again[better]
