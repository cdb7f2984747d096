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

from aenav.task.collision import segment_hits_grid, window_size
from aenav.task.octile import cell_centre, cell_of, descend, distance_field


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

    def __init__(self, map_size: float = 4.0, lookahead: int = 12) -> None:
        self.map_size, self.lookahead = map_size, lookahead
        self._fields = FieldCache()

    def reset(self, batch_size: int | None = None) -> None:
        self._fields.clear()

    def keep(self, mask: torch.Tensor) -> None:
        """Follow only the robots of ``mask`` (see :func:`~aenav.evaluation.rollout.rollout`)."""
        self._fields.keep(mask)

    @torch.no_grad()
    def act(self, grid: torch.Tensor, position: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        batch, n = grid.shape[0], grid.shape[-1]
        cell = self.map_size / n
        goal = cell_of(target, cell, n)
        here = cell_of(position, cell, n)
        field = self._fields.get_cells(grid, goal)
        path = descend(field, grid, here, self.lookahead)  # [B, K]
        points = cell_centre(path.flatten(), cell, n).view(batch, self.lookahead, 2)
        at_goal_cell = path == goal[:, None]
        points = torch.where(at_goal_cell[..., None], target[:, None], points)
        # Farthest visible path point; the exact test of the env, on every candidate at once.
        starts = position[:, None].expand_as(points).reshape(-1, 2)
        reach = self.lookahead * 1.5 * cell
        rows = torch.arange(batch, device=grid.device).repeat_interleave(self.lookahead)  # shares grids, no copies
        blocked = segment_hits_grid(
            starts, points.reshape(-1, 2), grid, cell, window_size(reach, cell), grid_index=rows
        ).view(batch, self.lookahead)
        visible = ~blocked
        last = torch.arange(self.lookahead, device=grid.device).expand(batch, -1)
        choice = torch.where(visible, last, -1).amax(1)
        choice = torch.where(choice < 0, 0, choice)  # nothing visible: take the next path cell
        waypoint = points[torch.arange(batch, device=grid.device), choice]
        reachable = torch.isfinite(field.flatten(1).gather(1, here[:, None])[:, 0])
        waypoint = torch.where(reachable[:, None], waypoint, target)  # no path: head straight at the target
        offset = waypoint - position
        return torch.atan2(offset[:, 1], offset[:, 0])
