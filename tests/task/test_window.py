"""Windows of cells around points, batched."""

from __future__ import annotations

import pytest
import torch

from aenav.task.window import paste_around, sum_around, value_at, window_around, window_sums


def test_windows_read_the_named_grids_without_copies():
    """``window_around(grid_index=...)``: each point's window of the grid it names, as from a copy of it."""
    gen = torch.Generator().manual_seed(2)
    grids = (torch.rand(3, 12, 12, generator=gen) < 0.3).float()
    index = torch.tensor([2, 0, 0, 1, 2, 1, 0])
    points = torch.rand(7, 2, generator=gen) * 1.2
    shared = window_around(grids, points, 5, 0.1, outside=1.0, grid_index=index)
    assert torch.equal(shared, window_around(grids[index], points, 5, 0.1, outside=1.0))


@pytest.mark.parametrize("size", [1, 3, 4, 7])
def test_a_window_holds_the_cells_around_the_point_and_outside_beyond_the_border(size):
    """Cell (r, c) of a window is map cell (i + r − S//2, j + c − S//2) of the point's cell (i, j), row ↔ y;
    beyond the border it reads ``outside``: against a cell-by-cell reading, at corners and off the map."""
    gen = torch.Generator().manual_seed(5)
    grid = torch.rand(3, 6, 6, generator=gen)
    points = torch.tensor([[0.05, 0.05], [0.59, 0.31], [0.33, 0.58]])  # cell size 0.1: a corner, an edge, inside
    window = window_around(grid, points, size, 0.1, outside=-1.0)
    for b, (x, y) in enumerate(points.tolist()):
        i, j = int(y // 0.1), int(x // 0.1)
        for r in range(size):
            for c in range(size):
                row, col = i + r - size // 2, j + c - size // 2
                expected = grid[b, row, col] if 0 <= row < 6 and 0 <= col < 6 else -1.0
                assert window[b, r, c] == expected


def test_a_cell_value_is_the_one_cell_window_of_the_named_grid():
    """``value_at``: the 1×1 ``window_around`` of grid ``grid_index[p]`` of a stack of grids (leading
    dimensions flattened), ``outside`` beyond the border, without copying the stack."""
    gen = torch.Generator().manual_seed(3)
    stack = torch.rand(4, 3, 10, 10, generator=gen)  # [B, steps, N, N]
    points = torch.cat((torch.rand(20, 2, generator=gen) * 1.0, torch.tensor([[-0.01, 0.5], [0.5, 1.0], [1.2, -3.0]])))
    rows = torch.randint(4, (len(points),), generator=gen)
    for step in range(3):
        got = value_at(stack, points, 0.1, outside=7.0, grid_index=rows * 3 + step)
        want = window_around(stack[:, step], points, 1, 0.1, outside=7.0, grid_index=rows)[:, 0, 0]
        assert torch.equal(got, want)
    assert (got[-3:] == 7.0).all()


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


def test_window_sums_read_the_3x3_window_of_each_point_on_the_map_and_one_cell_beyond():
    """``sum_around(window_sums(...))``: the sum of ``window_around``'s 3×3 window of grid ``grid_index[p]``,
    ``outside`` beyond the border, for points inside the map and in the ring of cells just beyond it;
    its ninth is the window's mean bit for bit on 0/1 grids (what the predictive planner's risk reads)."""
    gen = torch.Generator().manual_seed(6)
    grids = (torch.rand(3, 8, 8, generator=gen) < 0.4).float()
    points = torch.cat(
        (
            torch.rand(200, 2, generator=gen) * 1.0 - 0.1,  # cell size 0.1: cells -1..8 on each axis
            torch.tensor([[0.0, 0.0], [0.8, 0.8], [-0.1, 0.35], [0.8, -0.05], [0.7999, 0.0]]),
        )
    )
    rows = torch.randint(3, (len(points),), generator=gen)
    window = window_around(grids, points, 3, 0.1, outside=1.0, grid_index=rows).flatten(1)
    got = sum_around(window_sums(grids, outside=1.0), points, 0.1, grid_index=rows)
    assert torch.equal(got, window.sum(1))
    assert torch.equal(got / 9, window.mean(1))
