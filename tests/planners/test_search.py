"""The heading search and its distance-field cost-to-go, against plain per-point references."""

from __future__ import annotations

import math

import pytest
import torch

from aenav.planners.astar import FieldCache
from aenav.planners.search import UNREACHABLE, euclidean_cost, field_cost, field_moves, search_headings
from aenav.task import NavConfig, NavTask
from aenav.task.octile import cell_of, distance_field
from tests.helpers import random_grids


def reference_cost(field, grid, target, point, cell):
    """The cost-to-go and guide anchor of one point, as the definition reads: the best over the point's cell
    and its 8 neighbours one legal move away (on the map; a diagonal only past two free corners), each its
    field value plus the straight piece to its centre (to the target in the target's cell)."""
    n = grid.shape[-1]
    own_i = min(max(math.floor(point[1] / cell), 0), n - 1)
    own_j = min(max(math.floor(point[0] / cell), 0), n - 1)
    goal = (min(max(math.floor(target[1] / cell), 0), n - 1), min(max(math.floor(target[0] / cell), 0), n - 1))
    best, anchor = math.inf, None
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            i, j = own_i + di, own_j + dj
            if not (0 <= i < n and 0 <= j < n):
                continue
            if di and dj and (grid[i, own_j] > 0.5 or grid[own_i, j] > 0.5):
                continue
            centre = tuple(target) if (i, j) == goal else ((j + 0.5) * cell, (i + 0.5) * cell)
            value = float(field[i, j]) * cell + math.dist(point, centre)
            if value < best:
                best, anchor = value, centre
    if math.isinf(best):
        return UNREACHABLE + math.dist(point, target), None
    return best, anchor


def test_field_cost_is_the_best_legal_neighbour():
    n, cell = 10, 0.4
    grids, goals = random_grids(6, n, 0.3, seed=3)
    grids[5] = 0.0
    grids[5, :, 4] = 1.0  # a wall across the map: the target walled off for points on the other side
    goals[5] = 2 * n + 1
    field = distance_field(grids, goals)
    target = (torch.stack((goals % n, goals // n), 1).float() + torch.tensor([0.3, 0.7])) * cell
    gen = torch.Generator().manual_seed(0)
    points = torch.rand(6, 40, 2, generator=gen) * (n * cell + 0.4) - 0.2  # some off the map
    rows = torch.arange(6).repeat_interleave(40)
    cost = field_cost(field_moves(field, grids, cell), target, cell)
    values, guides = cost(points.reshape(-1, 2), rows), cost.guide(points.reshape(-1, 2), rows)
    for p, (point, r) in enumerate(zip(points.reshape(-1, 2).tolist(), rows.tolist(), strict=True)):
        value, anchor = reference_cost(field[r], grids[r], target[r].tolist(), point, cell)
        assert values[p].item() == pytest.approx(value, rel=1e-5, abs=1e-5)
        if anchor is not None:
            heading = math.atan2(anchor[1] - point[1], anchor[0] - point[0])
            assert math.cos(guides[p].item() - heading) == pytest.approx(1.0, abs=1e-5)
    assert (values[rows == 5] >= UNREACHABLE).any()  # the walled-off side ranks by plain distance


def test_field_cache_keeps_each_fields_moves():
    n, cell = 10, 0.4
    grids, goals = random_grids(4, n, 0.25, seed=5)
    target = (torch.stack((goals % n, goals // n), 1).float() + 0.5) * cell
    cache = FieldCache(moves=True)
    field = cache.get(grids, target, cell)
    assert torch.equal(cache.moves, field_moves(field, grids, cell))
    assert torch.equal(cache.goal, goals)
    changed = grids.clone()
    changed[2].view(-1)[(changed[2].view(-1) > 0.5).nonzero()[0]] = 0.0  # robot 2's grid changes
    before = cache.moves.clone()
    cache.get(changed, target, cell, wanted=torch.tensor([True, True, True, False]))
    assert torch.equal(cache.moves[2], field_moves(distance_field(changed[2:3], goals[2:3]), changed[2:3], cell)[0])
    assert torch.equal(cache.moves[[0, 1, 3]], before[[0, 1, 3]])
    cache.keep(torch.tensor([False, True, True, False]))
    assert torch.equal(cache.moves, field_moves(cache.get(changed[1:3], target[1:3], cell), changed[1:3], cell))
    with pytest.raises(ValueError, match="moves=True"):
        _ = FieldCache().moves


@pytest.mark.parametrize("use_field", [False, True])
def test_one_step_search_takes_the_best_surviving_first_step(use_field):
    """Depth 1: the first candidate that reaches the goal, else the surviving candidate with the lowest
    cost-to-go (the first of equals), else straight at the target; candidates: the fixed headings, straight
    at the target, then the guide's."""
    config = NavConfig()
    grids, _ = random_grids(64, config.grid_size, 0.12, seed=7)
    task = NavTask(config, maps=grids, seed=0)
    state = task.reset(64)
    target = state.target
    near = torch.rand(8, 2, generator=torch.Generator().manual_seed(1)) * 0.2 - 0.1
    target[:8] = (state.position[:8] + near).clamp(0.0, config.map_size)  # some goals one step away
    if use_field:
        field = distance_field(state.grid, cell_of(target, config.cell_size, config.grid_size))
        cost = field_cost(field_moves(field, state.grid, config.cell_size), target, config.cell_size)
    else:
        cost = euclidean_cost(target)
    heading, survived = search_headings(task, state.position, target, [state.grid], cost, branching=8, beam=16)
    rows = torch.arange(64)
    straight = torch.atan2(*(target - state.position).flip(-1).unbind(-1))
    options = [angle.expand(64) for angle in torch.arange(8) * (2 * math.pi / 8)]  # as the search spreads them
    options += [straight, cost.guide(state.position, rows)]
    for r in range(64):
        best, depth, lowest = straight[r].item(), 0, math.inf
        for option in options:
            end, out, hit = task.move_robot(state.position[r : r + 1], option[r : r + 1], state.grid[r : r + 1])
            if out.item() or hit.item():
                continue
            if torch.linalg.vector_norm(end - target[r]).item() <= config.goal_radius:
                best, depth = option[r].item(), 2
                break
            value = cost(end, rows[r : r + 1]).item()
            if value < lowest:
                best, depth, lowest = option[r].item(), 1, value
        assert (heading[r].item(), survived[r].item()) == (best, depth)
    assert (survived == 2).any() and (survived == 1).any()
