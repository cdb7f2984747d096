"""reachable(): a sound and tight bound on where moving obstacles can be, from the last grids."""

from __future__ import annotations

import pytest
import torch
import torch.nn.functional as F

from aenav.shield.reachable import reachable
from tests.helpers import moving_grids


def _grids(v_max: float) -> list[torch.Tensor]:
    return moving_grids(v_max, batch=32, steps=25, seed=5)


@pytest.mark.parametrize("v_max", [0.25, 1.0])
@pytest.mark.parametrize("steps", [1, 2, 3])
def test_every_obstacle_stays_inside_the_bound(v_max, steps):
    """The task's own dynamics (straight lines, reflections, passing through each other)."""
    grids = _grids(v_max)
    for t in range(len(grids) - steps):
        bound = reachable(grids[max(0, t - 2) : t + 1], steps)
        assert not ((grids[t + steps] > 0.5) & ~bound).any(), f"an obstacle left the bound at t={t}"


def test_history_makes_the_bound_smaller_than_plain_inflation():
    grids = _grids(1.0)
    bound = reachable(grids[10:13], 2).float().mean()
    inflated = F.max_pool2d(grids[12][:, None], 5, stride=1, padding=2).mean()
    assert bound < 0.8 * inflated


def test_a_cell_change_gives_the_direction():
    before, now = torch.zeros(1, 10, 10), torch.zeros(1, 10, 10)
    before[0, 5, 4], now[0, 5, 5] = 1.0, 1.0  # one cell to the east (+x, a column)
    bound = reachable([before, now], 1)[0]
    assert bound[5, 6] and bound[5, 5] and not bound[5, 4]  # east or stay, never back west
    assert bound[4:7, 5:7].all() and bound.sum() == 6  # north/south unknown: three rows


def test_reflections_off_the_border():
    before, now = torch.zeros(1, 10, 10), torch.zeros(1, 10, 10)
    before[0, 5, 1], now[0, 5, 0] = 1.0, 1.0  # reached the west border moving west
    assert reachable([before, now], 1)[0, 5].nonzero().squeeze(1).tolist() == [0]  # a reflection stays in the cell
    assert reachable([before, now], 2)[0, 5].nonzero().squeeze(1).tolist() == [0, 1]  # then it comes back
    still = torch.zeros(1, 10, 10)
    still[0, 5, 0] = 1.0  # stayed on the border: it may have just turned round
    assert reachable([still, still, still], 1)[0, 5].nonzero().squeeze(1).tolist() == [0, 1]


@pytest.mark.parametrize("frames, steps, match", [(1, 0, "steps"), (1, True, "steps"), (4, 1, "one to three")])
def test_bad_arguments_name_themselves(frames, steps, match):
    with pytest.raises(ValueError, match=match):
        reachable([torch.zeros(1, 5, 5)] * frames, steps)


def _reference_sources(frames, edge):
    """Every chain of cells the frames allow, one at a time (what ``_sources`` computes grouped)."""
    moves = [(a, b) for a in (-1, 0, 1) for b in (-1, 0, 1)]

    def shift(grid, move):
        di, dj = move
        n = grid.shape[-1]
        out = torch.zeros_like(grid)
        out[:, max(di, 0) : n + min(di, 0), max(dj, 0) : n + min(dj, 0)] = grid[
            :, max(-di, 0) : n + min(-di, 0), max(-dj, 0) : n + min(-dj, 0)
        ]
        return out

    def kind(last, before):
        sign = last if last else before if last == 0 and before else None
        if sign is not None:
            return "+" if sign > 0 else "-"
        return "s" if last == 0 and before == 0 else "u"

    now = frames[-1]
    if len(frames) == 1:
        chains = [((None, None), (None, None), now)]
    elif len(frames) == 2:
        chains = [(d, (None, None), now & shift(frames[0], d)) for d in moves]
    else:
        chains = [(d, p, now & shift(frames[1], d) & shift(frames[0], (d[0] + p[0], d[1] + p[1])))
                  for d in moves for p in moves]  # fmt: skip
    row_edge, col_edge = edge[:, 0, :, None], edge[:, 1, None, :]
    out = torch.zeros(now.shape[0], 4, 4, *now.shape[1:], dtype=torch.bool)
    for last, before, cells in chains:
        r, c = ("+-su".index(kind(a, b)) for a, b in zip(last, before, strict=True))
        on_row = row_edge if last[0] == 0 else torch.zeros_like(row_edge)
        on_col = col_edge if last[1] == 0 else torch.zeros_like(col_edge)
        out[:, r, c] |= cells & ~on_row & ~on_col
        out[:, 3, c] |= cells & on_row & ~on_col
        out[:, r, 3] |= cells & ~on_row & on_col
        out[:, 3, 3] |= cells & on_row & on_col
    return out


@pytest.mark.parametrize("history", [1, 2, 3])
def test_grouped_sources_are_those_of_every_chain_one_by_one(history):
    """The 5 × 5 grouping of chains per axis gives each cell the kinds that enumerating every
    chain of cells gives it, borders included."""
    from aenav.shield.reachable import _sources

    generator = torch.Generator().manual_seed(history)
    for _ in range(20):
        frames = [torch.rand(3, 9, 9, generator=generator) < 0.3 for _ in range(history)]
        edge = torch.rand(3, 2, 9, generator=generator) < 0.3
        assert torch.equal(_sources(frames, edge), _reference_sources(frames, edge))
