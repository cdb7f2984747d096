"""Hand-built states for rule tests."""

from __future__ import annotations

import math

import torch

from aenav.task import NavConfig, NavState, NavTask


def empty_grid(n: int = 40) -> torch.Tensor:
    return torch.zeros(n, n)


def task_on(grid: torch.Tensor, **config) -> NavTask:
    return NavTask(NavConfig(grid_size=grid.shape[-1], **config), maps=grid, seed=0)


def state_at(task: NavTask, position, target, grid: torch.Tensor | None = None, steps: int = 0) -> NavState:
    """A one-robot state at a chosen position and target on the task's first map."""
    grid = task.maps[:1] if grid is None else grid[None].float()
    return NavState(
        grid=grid,
        position=torch.tensor([position], dtype=torch.float32),
        target=torch.tensor([target], dtype=torch.float32),
        steps=torch.tensor([steps]),
        obstacles=torch.zeros(1, 0, 2),
        velocities=torch.zeros(1, 0, 2),
        active=torch.zeros(1, 0, dtype=torch.bool),
    )


def step_once(task: NavTask, position, heading: float, target=(3.9, 3.9), steps: int = 0):
    state = state_at(task, position, target, steps=steps)
    return task.step(state, torch.tensor([heading]))


def heading_towards(a, b) -> float:
    return math.atan2(b[1] - a[1], b[0] - a[0])


def random_grids(batch: int, n: int, density: float, seed: int) -> tuple[torch.Tensor, torch.Tensor]:
    """``batch`` random ``n``×``n`` grids and a free goal cell (flat index) on each."""
    gen = torch.Generator().manual_seed(seed)
    grids = (torch.rand(batch, n, n, generator=gen) < density).float()
    goals = torch.randint(0, n * n, (batch,), generator=gen)
    grids.view(batch, -1)[torch.arange(batch), goals] = 0.0
    return grids, goals


def moving_grids(v_max: float, batch: int, steps: int, seed: int) -> list[torch.Tensor]:
    """The grids of ``steps`` steps of moving-obstacle episodes (the robots stand still), first one included."""
    task = NavTask(NavConfig(moving=True, v_max=v_max), seed=seed)
    state = task.reset(batch)
    grids = [state.grid]
    for _ in range(steps):
        state, _ = task.step(state, torch.zeros(batch))
        grids.append(state.grid)
    return grids
