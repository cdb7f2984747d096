"""Obstacles: sampling, motion with reflection, rasterisation.

The single source of random maps: the environments, the autoencoder's dataset
and evaluation all draw their obstacles here. Everything is batched over maps
(leading dimension B) and vectorised over obstacles.
"""

from __future__ import annotations

import math

import torch


def sample_obstacle_cells(
    batch: int,
    grid_size: int,
    min_obstacles: int,
    max_obstacles: int,
    *,
    generator: torch.Generator | None = None,
    device: torch.device | str = "cpu",
) -> tuple[torch.Tensor, torch.Tensor]:
    """Draw K ~ U{min..max} distinct cells per map, uniformly at random.

    Returns ``cells`` ``[B, K_max]`` (flat index i·N + j, distinct within a row) and
    ``active`` ``[B, K_max]`` (the first K of each row are real obstacles). The
    top-K of i.i.d. uniform keys is a uniform K-subset, without a loop over maps.
    """
    n_cells = grid_size * grid_size
    counts = torch.randint(min_obstacles, max_obstacles + 1, (batch,), generator=generator, device=device)
    if max_obstacles == 0:
        empty = torch.zeros(batch, 0, dtype=torch.long, device=device)
        return empty, empty.bool()
    keys = torch.rand(batch, n_cells, generator=generator, device=device)
    cells = keys.topk(max_obstacles, dim=1, sorted=False).indices
    active = torch.arange(max_obstacles, device=device) < counts[:, None]
    return cells, active


def cell_centres(cells: torch.Tensor, grid_size: int, cell_size: float) -> torch.Tensor:
    """Centres ``[..., 2]`` (x, y) in metres of flat cell indices i·N + j."""
    i = torch.div(cells, grid_size, rounding_mode="floor")
    j = cells - i * grid_size
    return torch.stack((j, i), dim=-1).to(torch.float32).add_(0.5).mul_(cell_size)


def sample_velocities(
    active: torch.Tensor, v_max: float, *, generator: torch.Generator | None = None
) -> torch.Tensor:
    """Velocities ``[B, K, 2]``: direction uniform, speed uniform in [0, v_max]."""
    shape = active.shape
    angle = torch.rand(shape, generator=generator, device=active.device) * (2 * math.pi)
    speed = torch.rand(shape, generator=generator, device=active.device) * v_max
    return torch.stack((angle.cos(), angle.sin()), dim=-1) * speed[..., None]


def move_obstacles(
    centres: torch.Tensor, velocities: torch.Tensor, dt: float, map_size: float
) -> tuple[torch.Tensor, torch.Tensor]:
    """Advance centres by v·dt and reflect off the border of [0, L]².

    Folding the coordinate into [0, L] (a triangle wave of period 2L) is exact for
    any displacement, and the velocity flips once per odd number of border crossings.
    """
    moved = centres + velocities * dt
    folded = torch.remainder(moved, 2 * map_size)
    reflected = folded > map_size
    position = torch.where(reflected, 2 * map_size - folded, folded)
    odd = torch.remainder(torch.floor(moved / map_size), 2) == 1
    return position, torch.where(odd, -velocities, velocities)


def rasterise(centres: torch.Tensor, active: torch.Tensor, grid_size: int, cell_size: float) -> torch.Tensor:
    """Occupancy grid ``[B, N, N]`` (float 0/1): each active obstacle fills the cell of its centre.

    A centre on the far border (x = L) belongs to the last cell.
    """
    ij = torch.floor(centres / cell_size).long().clamp_(0, grid_size - 1)
    return cells_to_grid(ij[..., 1] * grid_size + ij[..., 0], active, grid_size)


def cells_to_grid(cells: torch.Tensor, active: torch.Tensor, grid_size: int) -> torch.Tensor:
    """Occupancy grid ``[B, N, N]`` (float 0/1) from flat cell indices ``[B, K]``.

    Inactive entries are scattered into a spare column that is dropped, so the
    scatter needs no masking and no loop.
    """
    batch = cells.shape[0]
    n_cells = grid_size * grid_size
    flat = torch.where(active, cells, n_cells)
    grid = torch.zeros(batch, n_cells + 1, device=cells.device)
    grid.scatter_(1, flat, 1.0)
    return grid[:, :n_cells].reshape(batch, grid_size, grid_size)
