"""Replanning A* with line-of-sight waypoints: the classical baseline that sees the map.

Every call replans on the current grid (on moving maps it sees only the current
snapshot): a shortest octile path from the robot's cell to the target's cell
(:mod:`aenav.task.octile`), then the robot heads for the farthest of the next
``lookahead`` path cells that it can see, by the env's own exact segment test. Static
maps reuse the distance field while the grid and the target stay the same.
"""

from __future__ import annotations

import math

import torch

from aenav.task.octile import cell_of, distance_field
from aenav.task.route import LOOKAHEAD, waypoint


class FieldCache:
    """Octile distance fields per robot, recomputed only for robots whose grid or target changed:
    on maps that do not move, each robot's field is computed once per episode."""

    def __init__(self) -> None:
        self._cache: tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor] | None = None

    def clear(self) -> None:
        self._cache = None

    def keep(self, mask: torch.Tensor) -> None:
        """Go on with the rows of ``mask`` only: their fields stay valid."""
        if self._cache is not None:
            self._cache = tuple(t[mask] for t in self._cache)

    def get(self, grid: torch.Tensor, target: torch.Tensor, cell_size: float,
            wanted: torch.Tensor | None = None) -> torch.Tensor:  # fmt: skip
        """Fields ``[B, N, N]`` towards each target's cell; only the rows of ``wanted`` (bool ``[B]``,
        default all) are brought up to date, the others may be stale."""
        return self.get_cells(grid, cell_of(target, cell_size, grid.shape[-1]), wanted)

    def get_cells(self, grid: torch.Tensor, goal: torch.Tensor, wanted: torch.Tensor | None = None) -> torch.Tensor:
        if self._cache is None or self._cache[0].shape != grid.shape:
            self._cache = (grid.clone(), goal.clone(), torch.full(grid.shape, math.inf, device=grid.device),
                           torch.zeros(grid.shape[0], dtype=torch.bool, device=grid.device))  # fmt: skip
        cached_grid, cached_goal, field, valid = self._cache
        stale = ~(valid & (cached_grid == grid).flatten(1).all(1) & (cached_goal == goal))
        if wanted is not None:
            stale &= wanted
        rows = stale.nonzero().squeeze(1)
        if rows.numel():
            field[rows] = distance_field(grid[rows], goal[rows])
            cached_grid[rows], cached_goal[rows], valid[rows] = grid[rows], goal[rows], True
        return field


class AStarPlanner:
    """Policy-API baseline: ``act(grid, position, target) -> heading``."""

    name = "astar"

    def __init__(self, map_size: float = 4.0, lookahead: int = LOOKAHEAD, clearance: float = 0.0) -> None:
        """``clearance``: cells by which occupied cells are inflated when choosing the visible waypoint
        (0, the baseline: the farthest waypoint in sight; ``aenav.task.route.ROUTE_CLEARANCE`` is the
        route frame's, so that this planner is what (1, 0) in that frame does)."""
        self.map_size, self.lookahead, self.clearance = map_size, lookahead, clearance
        self._fields = FieldCache()

    def reset(self, batch_size: int | None = None) -> None:
        self._fields.clear()

    def keep(self, mask: torch.Tensor) -> None:
        """Follow only the robots of ``mask`` (see :func:`~aenav.evaluation.rollout.rollout`)."""
        self._fields.keep(mask)

    @torch.inference_mode()
    def act(self, grid: torch.Tensor, position: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        cell = self.map_size / grid.shape[-1]
        field = self._fields.get_cells(grid, cell_of(target, cell, grid.shape[-1]))
        offset = waypoint(field, grid, position, target, cell, self.lookahead, self.clearance) - position
        return torch.atan2(offset[:, 1], offset[:, 0])
