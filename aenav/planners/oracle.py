"""``oracle``: a privileged upper bound, not a planner to deploy.

It is handed the true episode state (obstacle centres and velocities) through the rollout's
privileged hook (:func:`aenav.evaluation.rollout.decide`) and plans against the true future,
which TASK.md's dynamics make deterministic: the obstacles are moved ``horizon`` steps ahead by
the task's own motion and rasterisation, and a heading tree search (:mod:`aenav.planners.search`)
checks every step against the grid of its own time by the task's own collision rule. Cost-to-go:
the octile distance field on maps that do not move, the straight-line distance where they do, the
field over the map's walls where obstacles move among them (generated maps: the true walls).
Its success on a suite estimates the share of episodes that any planner can solve there.
``blind_walls``: it plans as if the obstacles inside a wall at the call were not there (they are in no
grid), so its success separates what a grid-only planner loses to obstacles it cannot see from what it
loses to not knowing the visible ones' motion (``sota_runs/navigation/levers/walls/blind/``).
"""

from __future__ import annotations

import torch

from aenav.planners.astar import FieldCache
from aenav.planners.search import check_search, euclidean_cost, per_row_cost, search_headings
from aenav.task import NavConfig, NavState, NavTask
from aenav.task.config import check_bool
from aenav.task.obstacles import move_obstacles, obstacle_cells


class OraclePlanner:
    """``act_privileged(state, config) -> heading``; ``act`` (the observation alone) is refused."""

    name = "oracle"
    privileged = True

    def __init__(self, horizon: int = 3, branching: int = 8, beam: int = 16, blind_walls: bool = False) -> None:
        check_search(horizon=horizon, branching=branching, beam=beam)
        check_bool("blind_walls", blind_walls)
        self.horizon, self.branching, self.beam, self.blind_walls = horizon, branching, beam, blind_walls
        self._fields = FieldCache(moves=True)
        self._wall_fields = FieldCache(moves=True)
        self._tasks: dict[tuple, NavTask] = {}

    def reset(self, batch_size: int | None = None) -> None:
        self._fields.clear()
        self._wall_fields.clear()

    def keep(self, mask: torch.Tensor) -> None:
        """Follow only the robots of ``mask`` (see :func:`~aenav.evaluation.rollout.rollout`)."""
        self._fields.keep(mask)
        self._wall_fields.keep(mask)

    def act(self, grid: torch.Tensor, position: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        raise TypeError(
            "the oracle is privileged: it plans on the true obstacle state, which the observation "
            "(grid, position, target) does not hold; evaluate it with aenav.evaluate, whose rollout hands it the state"
        )

    @torch.inference_mode()
    def act_privileged(self, state: NavState, config: NavConfig) -> torch.Tensor:
        task = self._task(config)
        if config.moving:
            grids, obstacles, velocities = [], state.obstacles, state.velocities
            active = self._seen(state, config) if self.blind_walls else state.active
            for _ in range(self.horizon):  # step d + 1 meets the grid after d + 1 obstacle moves
                obstacles, velocities = move_obstacles(obstacles, velocities, config.dt, config.map_size)
                grids.append(task.occupancy(obstacles, active, state.walls))
            cost = euclidean_cost(state.target)
            walled = state.walls.flatten(1).any(1) if state.walls.numel() else None
            if walled is not None and bool(walled.any()):
                walls = self._wall_fields.cost(state.walls, state.target, config.cell_size, wanted=walled)
                cost = per_row_cost(walled, walls, cost)
        else:
            grids = [state.grid] * self.horizon
            cost = self._fields.cost(state.grid, state.target, config.cell_size)
        heading, _ = search_headings(task, state.position, state.target, grids, cost, branching=self.branching,
                                     beam=self.beam)  # fmt: skip
        return heading

    @staticmethod
    def _seen(state: NavState, config: NavConfig) -> torch.Tensor:
        """``[B, K]``: the active obstacles whose cell is no wall's (those a grid can show)."""
        if not state.walls.numel():
            return state.active
        cells = obstacle_cells(state.obstacles, state.walls.shape[-1], config.cell_size)
        return state.active & (state.walls.flatten(1).gather(1, cells) < 0.5)

    def _task(self, config: NavConfig) -> NavTask:
        key = tuple(sorted(vars(config).items()))
        if key not in self._tasks:
            self._tasks[key] = NavTask(config, device="cpu")
        return self._tasks[key]
