"""The batched separating-axis test against an independent Liang–Barsky reference."""

from __future__ import annotations

import math

import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from aenav.task.collision import fan_hits_grid, segment_hits_grid, window_size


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


@pytest.mark.parametrize("tolerance", [0.0, 0.03])
def test_a_fan_of_segments_meets_the_cells_that_each_segment_meets(tolerance):
    """Segments from one point (a route's candidate waypoints), tested together, bit for bit as one
    by one over the whole map: dense grids, origins on the border, ends on cell corners (grazes)."""
    gen = torch.Generator().manual_seed(5)
    batch, count, n, cell, reach = 96, 12, 20, 0.1, 8
    grids = (torch.rand(batch, n, n, generator=gen) < 0.35).float()
    origin = torch.rand(batch, 2, generator=gen) * n * cell
    origin[:8, 0] = 0.0  # on the border
    origin[8:16] = torch.randint(0, n + 1, (8, 2), generator=gen) * cell  # on cell corners
    offset = torch.randint(-(reach - 2), reach - 1, (batch, count, 2), generator=gen) * cell
    jitter = torch.rand(batch, count, 2, generator=gen) * cell
    ends = origin[:, None] + offset + torch.where(torch.arange(count) % 2 == 0, 0.0, 1.0)[:, None] * jitter
    ends = ends.clamp(0.0, n * cell)
    fan = fan_hits_grid(origin, ends, grids, cell, reach, tolerance=tolerance)
    rows = torch.arange(batch).repeat_interleave(count)
    one_by_one = segment_hits_grid(origin[rows], ends.reshape(-1, 2), grids, cell, n + 3, tolerance=tolerance,
                                   grid_index=rows).view(batch, count)  # fmt: skip
    assert torch.equal(fan, one_by_one)
    assert 0.2 < fan.float().mean() < 0.95  # both answers occur
