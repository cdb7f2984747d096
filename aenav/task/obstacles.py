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
    ``active`` ``[B, K_max]`` (the first K of each row are real obstacles).
    """
    counts = torch.randint(min_obstacles, max_obstacles + 1, (batch,), generator=generator, device=device)
    active = torch.arange(max_obstacles, device=device) < counts[:, None]
    if max_obstacles == 0:
        return torch.zeros(batch, 0, dtype=torch.long, device=device), active
    n_cells = grid_size * grid_size
    if 4 * max_obstacles <= n_cells:
        cells, complete = _distinct_draws(batch, n_cells, max_obstacles, generator, device)
        redo = (~complete).nonzero().squeeze(1)
        if redo.numel():
            cells[redo] = _random_subsets(len(redo), n_cells, max_obstacles, generator, device)
    else:
        cells = _random_subsets(batch, n_cells, max_obstacles, generator, device)
    return cells, active


def _random_subsets(batch, n_cells, k, generator, device) -> torch.Tensor:
    """Uniform k-subsets as the top-k of i.i.d. keys: exact for any density, O(N²) per map."""
    keys = torch.rand(batch, n_cells, generator=generator, device=device)
    return keys.topk(k, dim=1, sorted=False).indices


def _distinct_draws(batch, n_cells, k, generator, device) -> tuple[torch.Tensor, torch.Tensor]:
    """Uniform k-subsets for sparse maps, O(k) per map: draw with replacement and keep the
    first occurrence of each cell (sequential draws that skip repeats are exactly uniform
    sampling without replacement). ``complete`` is False for the (astronomically rare)
    rows that drew fewer than k distinct cells."""
    draws = torch.randint(0, n_cells, (batch, k + 16 + k // 2), generator=generator, device=device)
    sorted_draws, order = draws.sort(dim=1, stable=True)
    repeat_sorted = torch.zeros_like(draws, dtype=torch.bool)
    repeat_sorted[:, 1:] = sorted_draws[:, 1:] == sorted_draws[:, :-1]
    keep = ~torch.empty_like(repeat_sorted).scatter_(1, order, repeat_sorted)
    rank = keep.cumsum(1) - 1
    slot = torch.where(keep & (rank < k), rank, k)  # slot k is a dump column
    cells = torch.zeros(batch, k + 1, dtype=torch.long, device=device)
    cells.scatter_(1, slot, draws)
    return cells[:, :k].contiguous(), keep.sum(1) >= k


def cell_centres(cells: torch.Tensor, grid_size: int, cell_size: float) -> torch.Tensor:
    """Centres ``[..., 2]`` (x, y) in metres of flat cell indices i·N + j."""
    i = torch.div(cells, grid_size, rounding_mode="floor")
    j = cells - i * grid_size
    return torch.stack((j, i), dim=-1).to(torch.float32).add_(0.5).mul_(cell_size)


def sample_velocities(active: torch.Tensor, v_max: float, *, generator: torch.Generator | None = None) -> torch.Tensor:
    """Velocities ``[B, K, 2]``: direction uniform, speed uniform in [0, v_max]."""
    shape = active.shape
    angle = torch.rand(shape, generator=generator, device=active.device) * (2 * math.pi)
    speed = torch.rand(shape, generator=generator, device=active.device) * v_max
    return torch.stack((angle.cos(), angle.sin()), dim=-1) * speed[..., None]


def move_obstacles(
    centres: torch.Tensor, velocities: torch.Tensor, dt: float, map_size: float
) -> tuple[torch.Tensor, torch.Tensor]:
    """Advance centres by v·dt and reflect off the border of [0, L]².

    One reflection per step is exact because ``NavConfig`` keeps v_max·dt < L.
    """
    moved = centres + velocities * dt
    low, high = moved < 0, moved > map_size
    position = torch.where(low, -moved, torch.where(high, 2 * map_size - moved, moved))
    return position, torch.where(low | high, -velocities, velocities)


def rasterise(centres: torch.Tensor, active: torch.Tensor, grid_size: int, cell_size: float) -> torch.Tensor:
    """Occupancy grid ``[B, N, N]`` (float 0/1): each active obstacle fills the cell of its centre.

    A centre on the far border (x = L) belongs to the last cell.
    """
    return cells_to_grid(obstacle_cells(centres, grid_size, cell_size), active, grid_size)


def obstacle_cells(centres: torch.Tensor, grid_size: int, cell_size: float) -> torch.Tensor:
    """Flat index ``row · N + column`` ``[B, K]`` of the cell that holds each obstacle's centre ``[B, K, 2]`` (x, y):
    the cell it occupies (a centre on the far border belongs to the last cell)."""
    ij = torch.floor(centres / cell_size).clamp_(0, grid_size - 1).long()
    return ij[..., 1] * grid_size + ij[..., 0]


def cells_to_grid(cells: torch.Tensor, active: torch.Tensor, grid_size: int) -> torch.Tensor:
    """Occupancy grid ``[B, N, N]`` (float 0/1) from flat cell indices ``[B, K]``.

    One flat write of 1s: inactive entries go to a spare slot past the end, so there
    is no masking, no host sync and no loop; shared cells are simply written twice.
    """
    batch, n_cells = cells.shape[0], grid_size * grid_size
    offset = torch.arange(batch, device=cells.device)[:, None] * n_cells
    index = torch.where(active, cells + offset, batch * n_cells)
    grid = torch.zeros(batch * n_cells + 1, device=cells.device)
    grid[index] = 1.0
    return grid[:-1].view(batch, grid_size, grid_size)
