"""Windows of cells around points, batched."""

from __future__ import annotations

import pytest
import torch

from aenav.task.window import paste_around, window_around


def test_windows_read_the_named_grids_without_copies():
    """``window_around(grid_index=...)``: each point's window of the grid it names, as from a copy of it."""
    gen = torch.Generator().manual_seed(2)
    grids = (torch.rand(3, 12, 12, generator=gen) < 0.3).float()
    index = torch.tensor([2, 0, 0, 1, 2, 1, 0])
    points = torch.rand(7, 2, generator=gen) * 1.2
    shared = window_around(grids, points, 5, 0.1, outside=1.0, grid_index=index)
    assert torch.equal(shared, window_around(grids[index], points, 5, 0.1, outside=1.0))


@pytest.mark.parametrize("dtype", [torch.bool, torch.float32])
def test_a_window_pasted_back_holds_the_map_within_its_radius(dtype):
    """``paste_around`` undoes ``window_around`` within ``radius`` of each cell (channels and all) and
    leaves zeros elsewhere, at borders and corners too."""
    grid = (torch.rand(4, 3, 10, 10, generator=torch.Generator().manual_seed(0)) < 0.5).to(dtype)
    centre = torch.tensor([[0, 0], [9, 4], [5, 5], [2, 9]])  # (row, column)
    position = (centre.flip(-1).float() + 0.5)[:, None].expand(-1, 3, -1)  # metres at cell size 1
    window = window_around(grid, position, 7, 1.0, outside=0.0)
    pasted = paste_around(window, centre, 2, 10)
    cells = torch.arange(10)
    near = (cells - centre[:, :1]).abs()[:, :, None].maximum((cells - centre[:, 1:]).abs()[:, None, :]) <= 2
    assert pasted.dtype == dtype and torch.equal(pasted, grid * near[:, None].to(dtype))
