"""``SafetyShield``: a heading filter around any policy of the Policy API.

A learned policy's few failures on static maps are mostly steps into an obstacle cell it
can see. The shield asks the task's own rule (:meth:`NavTask.move_robot`: out of map,
exact segment-versus-cell collision) whether the policy's step is safe on the grid the
robot observes, and if not turns to the nearest heading that is (candidates alternate
left and right of the policy's heading). Where no candidate is safe the policy's heading
is kept. On moving maps the grid is the one before the obstacles move (TASK.md's step
order), so the next step's obstacles are not in it; an obstacle moves at most v_max·dt per
step, so where a robot's grid has changed the shield inflates the obstacles by ``margin``
cells, then by fewer, and falls back to the plain grid where every inflated one leaves no
way out. Static maps never change, so they are checked as they are.

    policy = SafetyShield(aenav.Policy.load("agent.pt"))
    heading = policy.act(grid, position, target)
"""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F

from aenav.evaluation.rollout import HeadingPolicy
from aenav.task import NavConfig, NavTask


class SafetyShield:
    """``policy`` with unsafe steps turned to the nearest safe heading (``candidates`` of them
    spread evenly over the circle; ``margin`` cells of inflation where obstacles move)."""

    def __init__(self, policy: HeadingPolicy, *, candidates: int = 36, margin: int = 1) -> None:
        if isinstance(candidates, bool) or not isinstance(candidates, int) or candidates < 2:
            raise ValueError(f"candidates must be an integer ≥ 2, got {candidates!r}")
        if isinstance(margin, bool) or not isinstance(margin, int) or margin < 0:
            raise ValueError(f"margin must be a non-negative integer (cells), got {margin!r}")
        self.policy, self.margin = policy, margin
        if hasattr(policy, "grid_size"):  # a trained Policy's grid, for callers that ask (evaluation)
            self.grid_size = policy.grid_size
        self.map_size = getattr(policy, "map_size", NavConfig.map_size)
        self.step_size = getattr(policy, "step_size", NavConfig.step_size)
        k = torch.arange(1, candidates)
        # 0, +δ, −δ, +2δ, −2δ, …: the first safe one is the smallest turn.
        self.offsets = torch.cat([torch.zeros(1), ((k + 1) // 2) * torch.where(k % 2 == 1, 1.0, -1.0)])
        self.offsets = self.offsets * (2 * math.pi / candidates)
        self._tasks: dict[int, NavTask] = {}
        self._previous: torch.Tensor | None = None
        self._moving: torch.Tensor | None = None

    def reset(self, batch_size: int | None = None) -> None:
        """New episodes: forget the previous grids (and reset the wrapped policy)."""
        self.policy.reset(batch_size)
        self._previous = self._moving = None

    def _task(self, grid_size: int) -> NavTask:
        if grid_size not in self._tasks:
            config = NavConfig(grid_size=grid_size, map_size=self.map_size, step_size=self.step_size)
            self._tasks[grid_size] = NavTask(config, device="cpu")
        return self._tasks[grid_size]

    def _safe(self, task: NavTask, grid: torch.Tensor, position: torch.Tensor, heading: torch.Tensor) -> torch.Tensor:
        _, out, collision = task.move_robot(position, heading, grid)
        return ~out & ~collision

    @torch.no_grad()
    def act(self, grid: torch.Tensor, position: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        heading = self.policy.act(grid, position, target)
        grid, position = grid.float().to(heading.device), position.float().to(heading.device)
        task = self._task(grid.shape[-1])
        grids = [grid]
        previous, self._previous = self._previous, grid.clone()
        if previous is None or previous.shape != grid.shape:  # a new batch of episodes
            self._moving = torch.zeros(grid.shape[0], dtype=torch.bool, device=grid.device)
        else:  # once a robot's grid has changed, its obstacles move: it stays inflated for the episode
            self._moving = self._moving | (previous != grid).flatten(1).any(1)
        moving = self._moving
        if self.margin and moving.any():
            n, rows = grid.shape[-1], torch.arange(grid.shape[0], device=grid.device)
            i, j = (position / task.config.cell_size).floor().long().clamp(0, n - 1).unbind(-1)[::-1]
            for margin in range(1, self.margin + 1):  # the widest margin is tried first
                inflated = F.max_pool2d(grid[:, None], 2 * margin + 1, stride=1, padding=margin)[:, 0]
                inflated = torch.where(moving[:, None, None], inflated, grid)
                # The robot's own cell keeps its true state: next to an obstacle it must be able to move away.
                inflated[rows, i, j] = grid[rows, i, j]
                grids.insert(0, inflated)
        heading = heading.clone()
        pending = torch.arange(heading.numel(), device=heading.device)
        k = self.offsets.numel()
        for view in grids:  # the most inflated grid first, the plain one last
            if pending.numel() == 0:
                break
            rows = pending[~self._safe(task, view[pending], position[pending], heading[pending])]
            if rows.numel() == 0:  # every pending step is safe on this view
                break
            candidates = heading[rows, None] + self.offsets.to(heading.device)[None]  # [R, K]
            ok = self._safe(task, view[rows].repeat_interleave(k, 0), position[rows].repeat_interleave(k, 0),
                            candidates.reshape(-1)).view(-1, k)  # fmt: skip
            found = ok.any(1)
            heading[rows[found]] = candidates[found, ok[found].float().argmax(1)]
            pending = rows[~found]  # no way out on this view: the next one decides
        return heading
