"""Roll a policy out on the task core and count outcomes by the step's own events."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import torch

from aenav.task import NavState, NavTask

OUTCOMES = ("success", "collision", "out_of_map", "truncated")


class HeadingPolicy(Protocol):
    def reset(self, batch_size: int | None = None) -> None: ...
    def act(self, grid: torch.Tensor, position: torch.Tensor, target: torch.Tensor) -> torch.Tensor: ...


@dataclass
class Episodes:
    """B finished episodes. Paths are frozen after each episode's last step."""

    grid: torch.Tensor  # [B, N, N] the grid at reset
    end_grid: torch.Tensor  # [B, N, N] the grid at each episode's last step
    start: torch.Tensor  # [B, 2]
    target: torch.Tensor  # [B, 2]
    path: torch.Tensor  # [T + 1, B, 2] positions, index 0 = start
    outcome: torch.Tensor  # [B] int64 index into OUTCOMES
    steps: torch.Tensor  # [B] int64 steps taken
    returns: torch.Tensor  # [B] float sum of rewards
    obstacles: torch.Tensor | None  # [T + 1, B, K, 2] obstacle centres on moving maps
    active: torch.Tensor | None  # [B, K]

    def rates(self) -> dict[str, float]:
        counts = torch.bincount(self.outcome, minlength=len(OUTCOMES)).double()
        return {name: float(c) / len(self.outcome) for name, c in zip(OUTCOMES, counts, strict=False)}


@torch.no_grad()
def rollout(
    task: NavTask,
    policy: HeadingPolicy,
    batch_size: int | None = None,
    *,
    state: NavState | None = None,
    record_obstacles: bool = True,
) -> Episodes:
    """Run ``batch_size`` fresh episodes (or the episodes of a given ``state``) to their end,
    all robots stepped together (``record_obstacles`` keeps the obstacles' tracks on moving
    maps, for pictures)."""
    if state is None:
        state = task.reset(batch_size)
    batch_size = state.batch_size
    policy.reset(batch_size)
    start_grid = end_grid = state.grid
    path = [state.position]
    tracks = [state.obstacles] if task.config.moving and record_obstacles else None
    alive = torch.ones(batch_size, dtype=torch.bool, device=task.device)
    outcome = torch.full((batch_size,), -1, dtype=torch.long, device=task.device)
    returns = torch.zeros(batch_size, device=task.device)
    steps = torch.zeros(batch_size, dtype=torch.long, device=task.device)
    for _ in range(task.config.max_steps):
        heading = policy.act(state.grid, state.position, state.target)
        state, result = task.step(state, heading)
        events = torch.stack((result.success, result.collision, result.out_of_map, result.truncated), -1)
        ended = alive & events.any(-1)
        outcome = torch.where(ended, events.float().argmax(-1), outcome)
        end_grid = torch.where(alive[:, None, None], state.grid, end_grid)
        returns = returns + torch.where(alive, result.reward, 0.0)
        steps = steps + alive.long()
        path.append(torch.where(alive[:, None], state.position, path[-1]))
        if tracks is not None:
            tracks.append(state.obstacles)
        alive = alive & ~ended
        if not alive.any():
            break
    return Episodes(
        grid=start_grid,
        end_grid=end_grid,
        start=path[0],
        target=state.target,
        path=torch.stack(path),
        outcome=outcome,
        steps=steps,
        returns=returns,
        obstacles=torch.stack(tracks) if tracks is not None else None,
        active=state.active if tracks is not None else None,
    )
