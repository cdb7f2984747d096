"""The batched separating-axis test against an independent Liang–Barsky reference."""

from __future__ import annotations

import math

import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from aenav.task.collision import segment_hits_grid, window_size


def liang_barsky_hits(p, q, grid, cell):
    """Reference: clip the segment against each occupied closed square (plain Python floats)."""
    (px, py), (qx, qy) = p, q
    dx, dy = qx - px, qy - py
    n = len(grid)
    for i in range(n):
        for j in range(n):
            if not grid[i][j]:
                continue
            t0, t1 = 0.0, 1.0
            ok = True
            for d, start, lo, hi in ((dx, px, j * cell, (j + 1) * cell), (dy, py, i * cell, (i + 1) * cell)):
                if d == 0.0:
                    if start < lo or start > hi:
                        ok = False
                    continue
                a, b = (lo - start) / d, (hi - start) / d
                t0, t1 = max(t0, min(a, b)), min(t1, max(a, b))
            if ok and t0 <= t1:
                return True
    return False


@settings(max_examples=300, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    x=st.floats(0.0, 1.6),
    y=st.floats(0.0, 1.6),
    heading=st.floats(-math.pi, math.pi),
    n=st.sampled_from([8, 16]),
)
def test_matches_liang_barsky(seed, x, y, heading, n):
    cell = 1.6 / n
    step = 0.1
    gen = torch.Generator().manual_seed(seed)
    grid = (torch.rand(n, n, generator=gen) < 0.3).float()
    p = torch.tensor([[x, y]], dtype=torch.float64)
    q = p + step * torch.tensor([[math.cos(heading), math.sin(heading)]], dtype=torch.float64)
    ours = bool(segment_hits_grid(p, q, grid[None], cell, window_size(step, cell), tolerance=0.0)[0])
    reference = liang_barsky_hits(p[0].tolist(), q[0].tolist(), grid.tolist(), cell)
    assert ours == reference


def test_long_steps_use_a_wide_enough_window():
    # A step as long as three cells still sees the obstacle in the middle of its path.
    grid = torch.zeros(1, 10, 10)
    grid[0, 5, 6] = 1.0
    p = torch.tensor([[0.45 * 1.0, 0.55]])
    q = torch.tensor([[0.75, 0.55]])
    assert segment_hits_grid(p, q, grid, 0.1, window_size(0.3, 0.1))[0]


def test_cells_outside_the_grid_are_free():
    grid = torch.ones(1, 4, 4)
    grid[0, 0, 0] = 0.0
    p = torch.tensor([[0.05, 0.05]])
    q = torch.tensor([[-0.05, 0.05]])  # leaves through the left border
    assert not segment_hits_grid(p, q, grid, 0.1, window_size(0.1, 0.1))[0]


def test_grid_index_reads_the_named_grid_without_copies():
    """Many candidate segments share one batch of grids: the answers match copies of those grids."""
    gen = torch.Generator().manual_seed(0)
    grids = (torch.rand(3, 12, 12, generator=gen) < 0.3).float()
    index = torch.tensor([2, 0, 0, 1, 2, 1, 0])
    p = torch.rand(7, 2, generator=gen) * 1.2
    angle = torch.rand(7, generator=gen) * 2 * math.pi
    q = p + 0.1 * torch.stack((angle.cos(), angle.sin()), -1)
    shared = segment_hits_grid(p, q, grids, 0.1, window_size(0.1, 0.1), grid_index=index)
    assert torch.equal(shared, segment_hits_grid(p, q, grids[index], 0.1, window_size(0.1, 0.1)))
