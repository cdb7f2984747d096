"""The batched octile reference planner against a plain Dijkstra."""

from __future__ import annotations

import heapq
import math

import pytest
import torch

from aenav.task import octile
from aenav.task.octile import DIAGONAL, STRAIGHT, descend, distance_field, reference_length
from tests.helpers import random_grids


def dijkstra(grid: list[list[float]], goal: tuple[int, int]) -> list[list[float]]:
    """Textbook Dijkstra over 8-connected cell centres, octile costs, no corner cutting."""
    n = len(grid)
    dist = [[math.inf] * n for _ in range(n)]
    dist[goal[0]][goal[1]] = 0.0
    queue = [(0.0, goal)]
    while queue:
        d, (i, j) = heapq.heappop(queue)
        if d > dist[i][j]:
            continue
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                a, b = i + di, j + dj
                if (di, dj) == (0, 0) or not (0 <= a < n and 0 <= b < n) or grid[a][b]:
                    continue
                if di and dj and (grid[i + di][j] or grid[i][j + dj]):
                    continue
                step = math.sqrt(2.0) if di and dj else 1.0
                if d + step < dist[a][b]:
                    dist[a][b] = d + step
                    heapq.heappush(queue, (d + step, (a, b)))
    return dist


def test_matches_dijkstra_on_random_maps():
    grids, goals = random_grids(12, 16, 0.3, seed=0)
    field = distance_field(grids, goals)
    for b in range(12):
        expected = torch.tensor(dijkstra(grids[b].tolist(), (int(goals[b]) // 16, int(goals[b]) % 16))).float()
        unreachable = torch.isinf(expected)
        assert torch.equal(torch.isinf(field[b]), unreachable)
        assert torch.allclose(field[b][~unreachable], expected[~unreachable], atol=1e-4)
        assert (~unreachable).sum() > 1  # the comparison covered real paths


def test_no_corner_cutting():
    grid = torch.zeros(1, 3, 3)
    grid[0, 0, 1] = 1.0  # blocks the diagonal (0, 0) -> (1, 1) on one side
    field = distance_field(grid, torch.tensor([0]))
    assert field[0, 1, 1].item() == 2.0  # around the corner, not √2
    assert field[0, 1, 0].item() == 1.0


def test_unreachable_and_reference_length():
    grid = torch.zeros(2, 10, 10)
    grid[1, :, 5] = 1.0  # a full wall
    start = torch.tensor([[0.05, 0.05], [0.05, 0.05]])
    target = torch.tensor([[0.95, 0.05], [0.95, 0.05]])
    length = reference_length(grid, start, target, 0.1)
    assert math.isclose(length[0].item(), 0.9, abs_tol=1e-5)
    assert math.isinf(length[1].item())


def test_both_solvers_give_the_same_bits():
    """The raster sweeps (large batches) and the whole-grid sweeps (small ones) reach the same
    fixed point with the same float32 additions: bit-identical fields, on random and walled maps."""
    from aenav.task.octile import DIAGONAL, _jacobi, _shift, _sweeping

    gen = torch.Generator().manual_seed(1)
    grids = (torch.rand(24, 20, 20, generator=gen) < torch.linspace(0.05, 0.45, 24)[:, None, None]).float()
    grids[::3, 10, :17] = 1.0  # walls with a gap: paths that turn back
    grids[1::3, :, 7] = 1.0
    grids[1::3, 15, 7] = 0.0
    goals = torch.randint(0, 400, (24,), generator=gen)
    grids.view(24, -1)[torch.arange(24), goals] = 0.0
    free = grids < 0.5
    dist = torch.full(grids.shape, math.inf)
    dist.view(24, -1)[torch.arange(24), goals] = 0.0
    ok = {m: _shift(free, m[0], 0, False) & _shift(free, 0, m[1], False) & _shift(free, *m, False) & free
          for m in DIAGONAL}  # fmt: skip
    a, b = _jacobi(dist, free, ok), _sweeping(dist, free, ok)
    assert torch.equal(a, b)
    assert torch.isfinite(a).sum() > 24 * 100


def test_relaxing_from_an_old_field_gives_the_cold_bits():
    """``bound``: the field of a grid with more cells occupied bounds the new one from above."""
    grid, goal = random_grids(16, 40, 0.3, seed=0)
    old = distance_field(grid, goal)
    freed = grid * (torch.rand(16, 40, 40, generator=torch.Generator().manual_seed(1)) < 0.7)
    assert torch.equal(distance_field(freed, goal, bound=old), distance_field(freed, goal))


def _descend_one(field: torch.Tensor, grid: torch.Tensor, cell: int, steps: int) -> list[int]:
    """One map, one move at a time: of the moves that realise the distance, the lowest cell (the first)."""
    n, path = grid.shape[-1], []
    for _ in range(steps):
        i, j = divmod(cell, n)
        best = cell
        for di, dj in STRAIGHT + DIAGONAL:
            a, b = i + di, j + dj
            if not (0 <= a < n and 0 <= b < n) or grid[a, b] > 0.5:
                continue
            if di and dj and (grid[a, j] > 0.5 or grid[i, b] > 0.5):
                continue
            cost = math.sqrt(2.0) if di and dj else 1.0
            if field[a, b] + cost <= field[i, j] + 1e-4 and field[a, b] < field.flatten()[best]:
                best = a * n + b
        cell = best
        path.append(cell)
    return path


@pytest.mark.parametrize("successor_cells", [0, 10**9], ids=["step_by_step", "successor_map"])
def test_descend_follows_the_distance_move_by_move(monkeypatch, successor_cells):
    """Both walks (each path cell's moves step by step, and every cell's move first) give the reference."""
    monkeypatch.setattr(octile, "SUCCESSOR_CELLS", successor_cells)
    grids, goals = random_grids(24, 12, 0.3, 7)
    fields = distance_field(grids, goals)
    starts = torch.randint(0, 144, (24,), generator=torch.Generator().manual_seed(8))
    paths = descend(fields, grids, starts, 20)
    for k in range(24):
        assert paths[k].tolist() == _descend_one(fields[k], grids[k], int(starts[k]), 20)
    reached = torch.isfinite(fields.flatten(1).gather(1, starts[:, None])[:, 0])
    assert (paths[reached, -1] == goals[reached]).any()  # some paths arrive, and then stay


def test_kept_moves_give_the_same_path_and_stale_rows_are_weighed_afresh():
    """A caller's kept successors (the route's ``goal_moves``) give descend's own path; rows it marks
    not current are walked step by step, whatever their table holds."""
    grids, goals = random_grids(24, 12, 0.3, 9)
    fields = distance_field(grids, goals)
    starts = torch.randint(0, 144, (24,), generator=torch.Generator().manual_seed(10))
    expected = descend(fields, grids, starts, 20)
    moves = octile.successors(fields, grids)
    assert moves.shape == (24, 14 * 14)
    assert torch.equal(descend(fields, grids, starts, 20, moves), expected)
    current = torch.arange(24) % 3 != 0
    moves[~current] = 0  # stale rows: anything that indexes the row
    assert torch.equal(descend(fields, grids, starts, 20, moves, current), expected)


def test_waypoint_is_the_same_with_fans_and_with_windows(monkeypatch):
    """Large batches test each robot's candidates as one fan: the same waypoints as a window each."""
    from aenav.task import route

    grids, goals = random_grids(64, 40, 0.3, seed=3)
    gen = torch.Generator().manual_seed(4)
    target = (torch.stack((goals % 40, goals // 40), 1).float() + torch.rand(64, 2, generator=gen)) * 0.1
    position = torch.rand(64, 2, generator=gen) * 4.0
    field = distance_field(grids, goals)
    found = {}
    for fan in (0, 10**9):
        monkeypatch.setattr(route, "FAN_SEGMENTS", fan)
        found[fan] = [route.waypoint(field, grids, position, target, 0.1, clearance=c) for c in (0.0, 0.3)]
    assert all(torch.equal(a, b) for a, b in zip(found[0], found[10**9], strict=True))
