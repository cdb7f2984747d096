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


def one_obstacle_grids(velocity: tuple[float, float], steps: int = 12) -> list[torch.Tensor]:
    """The 40×40 grids of one obstacle from (2.03, 1.57) m at ``velocity`` (m/s), reflections included."""
    from aenav.task.obstacles import move_obstacles, rasterise

    centre, v = torch.tensor([[[2.03, 1.57]]]), torch.tensor([[velocity]])
    active = torch.ones(1, 1, dtype=torch.bool)
    grids = []
    for _ in range(steps):
        grids.append(rasterise(centre, active, 40, 0.1))
        centre, v = move_obstacles(centre, v, 0.1, 4.0)
    return grids


def cells_near(position: torch.Tensor, reach: int, n: int = 40) -> torch.Tensor:
    """``[B, n, n]`` bool: the cells within ``reach`` cells (Chebyshev) of each robot's cell (0.1 m cells)."""
    centre = (position / 0.1).floor().long().clamp(0, n - 1).flip(-1)
    cells = torch.arange(n)
    return (cells - centre[:, :1]).abs()[:, :, None].maximum((cells - centre[:, 1:]).abs()[:, None, :]) <= reach
