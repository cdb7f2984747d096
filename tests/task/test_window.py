"""Windows of cells around points, batched."""

from __future__ import annotations

import torch

from aenav.task.window import window_around


def test_windows_read_the_named_grids_without_copies():
    """``window_around(grid_index=...)``: each point's window of the grid it names, as from a copy of it."""
    gen = torch.Generator().manual_seed(2)
    grids = (torch.rand(3, 12, 12, generator=gen) < 0.3).float()
    index = torch.tensor([2, 0, 0, 1, 2, 1, 0])
    points = torch.rand(7, 2, generator=gen) * 1.2
    shared = window_around(grids, points, 5, 0.1, outside=1.0, grid_index=index)
    assert torch.equal(shared, window_around(grids[index], points, 5, 0.1, outside=1.0))
