"""Egocentric patches: the P×P cells around the robot's cell, batched."""

from __future__ import annotations

import torch


def egocentric_patch(grid: torch.Tensor, position: torch.Tensor, patch_size: int, cell_size: float) -> torch.Tensor:
    """``[..., P, P]`` occupancy around the cell of ``position`` (row ↔ y, column ↔ x, as
    the grid); cells beyond the map's border count as occupied (leaving the map ends an
    episode just as a collision does). ``grid`` is ``[..., N, N]``, ``position`` ``[..., 2]``."""
    batch_shape = grid.shape[:-2]
    n = grid.shape[-1]
    flat_grid = grid.reshape(-1, n * n)
    cell = torch.floor(position.reshape(-1, 2) / cell_size).long()  # (j, i), may lie outside the map
    offsets = torch.arange(patch_size, device=grid.device) - patch_size // 2
    rows = cell[:, 1, None] + offsets  # [B, P]
    cols = cell[:, 0, None] + offsets
    inside = ((rows >= 0) & (rows < n))[:, :, None] & ((cols >= 0) & (cols < n))[:, None, :]
    index = rows.clamp(0, n - 1)[:, :, None] * n + cols.clamp(0, n - 1)[:, None, :]
    values = flat_grid.gather(1, index.flatten(1)).view(-1, patch_size, patch_size)
    patch = torch.where(inside, values, torch.ones((), dtype=grid.dtype, device=grid.device))
    return patch.reshape(*batch_shape, patch_size, patch_size)
