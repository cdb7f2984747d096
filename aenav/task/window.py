"""The square window of cells around a point, batched: egocentric patches (what the ``ego``
encoder sees) and the neighbourhood that the potential field reads come from here."""

from __future__ import annotations

import torch


def window_around(
    grid: torch.Tensor,
    position: torch.Tensor,
    size: int,
    cell_size: float,
    *,
    outside: float,
    grid_index: torch.Tensor | None = None,
) -> torch.Tensor:
    """``[..., S, S]`` occupancy of the ``size``×``size`` cells centred on the cell of
    ``position`` (row ↔ y, column ↔ x, as the grid); cells beyond the map's border read
    ``outside``. ``grid`` is ``[..., N, N]``, ``position`` ``[..., 2]`` (metres); with ``grid_index``
    ``[P]``, point ``p`` of ``position`` ``[P, 2]`` reads ``grid[grid_index[p]]`` (no copies of grids)."""
    batch_shape = grid.shape[:-2]
    n = grid.shape[-1]
    flat_grid = grid.reshape(-1, n * n)
    cell = torch.floor(position.reshape(-1, 2) / cell_size).long()  # (j, i), may lie outside the map
    lines = cell.flip(-1)[:, :, None] + cell_offsets(size, -(size // 2), grid.device)  # [B, (rows, columns), S]
    clamped = lines.clamp(0, n - 1)
    on_map = clamped == lines
    inside = on_map[:, 0, :, None] & on_map[:, 1, None, :]
    index = clamped[:, 0, :, None] * n + clamped[:, 1, None, :]
    if grid_index is None:
        values = flat_grid.gather(1, index.flatten(1)).view(-1, size, size)
    else:
        values = flat_grid.reshape(-1)[grid_index[:, None] * (n * n) + index.flatten(1)].view(-1, size, size)
    window = torch.where(inside, values, torch.full((), outside, dtype=grid.dtype, device=grid.device))
    return window.reshape(*(batch_shape if grid_index is None else grid_index.shape), size, size)


def cell_offsets(size: int, start: int, device: torch.device) -> torch.Tensor:
    """``arange(start, start + size)``, made once per size, start and device: the cell offsets of a
    window or a segment's neighbourhood (a one-robot decision reads a few dozen of them, each a few
    dozen small ops). Shared: never write to it."""
    key = (size, start, device)
    if key not in _OFFSETS:
        _OFFSETS[key] = torch.arange(start, start + size, device=device)
    return _OFFSETS[key]


_OFFSETS: dict[tuple[int, int, torch.device], torch.Tensor] = {}


def value_at(grid: torch.Tensor, position: torch.Tensor, cell_size: float, *, outside: float,
             grid_index: torch.Tensor) -> torch.Tensor:  # fmt: skip
    """``[P]``: the value of the cell of each point ``position`` ``[P, 2]`` (metres) in grid
    ``grid_index[p]`` of ``grid`` ``[..., N, N]`` (its leading dimensions flattened), ``outside``
    beyond the map's border: :func:`window_around`'s 1×1 window, read without building one (a
    search reads one cell per node, and the grids stay where they are, uncopied)."""
    n = grid.shape[-1]
    cell = torch.floor(position / cell_size).long()  # (j, i), may lie outside the map
    inside = ((cell >= 0) & (cell < n)).all(-1)
    cell = cell.clamp(0, n - 1)
    values = grid.reshape(-1)[(grid_index * n + cell[:, 1]) * n + cell[:, 0]]
    return torch.where(inside, values, torch.full((), outside, dtype=grid.dtype, device=grid.device))


def window_sums(grid: torch.Tensor, *, outside: float) -> torch.Tensor:
    """``[B, N + 2, N + 2]``: the sum of the 3×3 cells around every cell of ``grid`` ``[B, N, N]``
    and of the ring just beyond its border (entry ``[b, i + 1, j + 1]``: centre cell (i, j), i, j in
    -1..N), cells beyond the border reading ``outside``; :func:`sum_around` reads it. Made once for a
    grid that many points read (a search's nodes), not a window per point: columns of three summed along
    the contiguous rows, then three of them (a pooling takes many times as long for a batch). Exact where
    the values are small integers (0/1 grids), whatever order they are added in."""
    padded = torch.nn.functional.pad(grid, (2, 2, 2, 2), value=outside)
    threes = padded.unfold(-2, 3, 1).sum(-1)  # [B, N + 2, N + 4]
    return threes[..., :-2] + threes[..., 1:-1] + threes[..., 2:]


def sum_around(sums: torch.Tensor, position: torch.Tensor, cell_size: float, *, grid_index: torch.Tensor
               ) -> torch.Tensor:  # fmt: skip
    """``[P]``: the 3×3 sum of :func:`window_sums` ``sums`` around the cell of each point ``position``
    ``[P, 2]`` (metres) in grid ``grid_index[p]``, the value of ``window_around(grid, position, 3, ...)``
    summed, for every point whose cell lies at most one cell beyond the map (any farther is clamped
    to that ring: a caller's step there has left the map)."""
    side = sums.shape[-1]
    cell = (torch.floor(position / cell_size).long() + 1).clamp(0, side - 1)  # (j, i) + 1
    return sums.reshape(-1)[(grid_index * side + cell[:, 1]) * side + cell[:, 0]]


def paste_around(window: torch.Tensor, centre: torch.Tensor, radius: int, n: int) -> torch.Tensor:
    """``[B, ..., N, N]``: the ``radius`` cells around each window's centre (window cell S//2 of
    ``window`` ``[B, ..., S, S]`` sits on map cell ``centre`` ``[B, 2]``, row and column), zero (False)
    elsewhere: the way back from a window to the map, any dtype."""
    batch, half = window.shape[0], window.shape[-1] // 2
    part = window[..., half - radius : half + radius + 1, half - radius : half + radius + 1]
    lead, side = part.shape[1:-2], n + 2 * radius
    steps = torch.arange(2 * radius + 1, device=window.device)
    rows, cols = centre[:, 0, None] + steps, centre[:, 1, None] + steps  # in a grid padded by radius
    flat = (rows[:, :, None] * side + cols[:, None, :]).flatten(1).view(batch, *(1,) * len(lead), -1)
    padded = window.new_zeros(batch, *lead, side * side)
    padded.scatter_(-1, flat.expand(batch, *lead, -1), part.flatten(-2))
    return padded.view(batch, *lead, side, side)[..., radius : radius + n, radius : radius + n]


def egocentric_patch(grid: torch.Tensor, position: torch.Tensor, patch_size: int, cell_size: float) -> torch.Tensor:
    """The ``ego`` encoder's input: cells beyond the border count as occupied (leaving the map
    ends an episode just as a collision does)."""
    return window_around(grid, position, patch_size, cell_size, outside=1.0)
