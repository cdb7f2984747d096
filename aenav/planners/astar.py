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

from aenav.planners.search import field_cost, field_moves
from aenav.task.octile import cell_of, distance_field
from aenav.task.route import LOOKAHEAD, waypoint


class FieldCache:
    """Octile distance fields per robot, recomputed only for robots whose grid or target changed:
    on maps that do not move, each robot's field is computed once per episode. With ``moves``, each
    field's legal moves too (:func:`~aenav.planners.search.field_moves`, :attr:`moves`), which a search's
    cost-to-go reads at every node: built with the field, not at every decision."""

    def __init__(self, moves: bool = False) -> None:
        self._with_moves = moves
        self._cache: tuple[torch.Tensor, ...] | None = None

    def clear(self) -> None:
        self._cache = None

    def keep(self, mask: torch.Tensor) -> None:
        """Go on with the rows of ``mask`` only: their fields stay valid."""
        if self._cache is not None:
            self._cache = tuple(t[mask] for t in self._cache)

    @property
    def goal(self) -> torch.Tensor:
        """``[B]``: each field's goal cell (flat index), as of the last :meth:`get`."""
        return self._cache[1]

    @property
    def moves(self) -> torch.Tensor:
        """``[B, N·N, 9]``: each field's legal moves (``moves=True``), as of the last :meth:`get`; stale
        where the field is."""
        if not self._with_moves:
            raise ValueError("this FieldCache keeps no moves: build it with FieldCache(moves=True)")
        return self._cache[4]

    def get(self, grid: torch.Tensor, target: torch.Tensor, cell_size: float,
            wanted: torch.Tensor | None = None) -> torch.Tensor:  # fmt: skip
        """Fields ``[B, N, N]`` towards each target's cell; only the rows of ``wanted`` (bool ``[B]``,
        default all) are brought up to date, the others may be stale."""
        return self.get_cells(grid, cell_of(target, cell_size, grid.shape[-1]), wanted, cell_size)

    def cost(self, grid: torch.Tensor, target: torch.Tensor, cell_size: float, wanted: torch.Tensor | None = None):
        """:meth:`get`, then the heading search's cost-to-go down the fields (:func:`~aenav.planners.search.field_cost`;
        ``moves=True``)."""
        self.get(grid, target, cell_size, wanted=wanted)
        return field_cost(self.moves, target, cell_size, goal=self.goal)

    def get_cells(self, grid: torch.Tensor, goal: torch.Tensor, wanted: torch.Tensor | None = None,
                  cell_size: float | None = None) -> torch.Tensor:  # fmt: skip
        """:meth:`get` for goal cells (flat indices); ``cell_size`` is needed only for the moves."""
        if self._cache is None or self._cache[0].shape != grid.shape:
            batch, n = grid.shape[0], grid.shape[-1]
            self._cache = (grid.clone(), goal.clone(), torch.full(grid.shape, math.inf, device=grid.device),
                           torch.zeros(batch, dtype=torch.bool, device=grid.device))  # fmt: skip
            if self._with_moves:
                self._cache += (torch.full((batch, n * n, 9), math.inf, device=grid.device),)
        cached_grid, cached_goal, field, valid, *moves = self._cache
        stale = ~(valid & (cached_grid == grid).flatten(1).all(1) & (cached_goal == goal))
        if wanted is not None:
            stale &= wanted
        rows = stale.nonzero().squeeze(1)
        if rows.numel():
            field[rows] = distance_field(grid[rows], goal[rows])
            cached_grid[rows], cached_goal[rows], valid[rows] = grid[rows], goal[rows], True
            if moves:
                if cell_size is None:
                    raise ValueError("FieldCache(moves=True) needs the cell size to build the moves")
                moves[0][rows] = field_moves(field[rows], grid[rows], cell_size)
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
