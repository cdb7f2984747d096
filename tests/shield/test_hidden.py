"""Obstacles among walls: tracked beside a wall from the carried hulls, and followed into one."""

from __future__ import annotations

import math

import pytest
import torch

from aenav.planners import TrackedPlanner
from aenav.shield import SafetyShield
from aenav.shield.hidden import Hidden
from aenav.shield.history import GridHistory
from aenav.shield.walls import WALL_AFTER

N, CELL = 40, 0.1
WALL = (20, 23)  # the rows of a thick wall, full length: an obstacle crossing it is hidden for a while
VELOCITY = (0.5, 0.3)  # cells per step, rows and columns: it goes in at row 20 and comes out at row 23


def _crossing(steps: int) -> tuple[list[torch.Tensor], list[tuple[int, int]]]:
    """Grids of the wall and one obstacle walking across it at :data:`VELOCITY` from (2.3, 3.1), and its cell at
    each grid."""
    grids, cells = [], []
    for t in range(steps):
        grid = torch.zeros(1, N, N)
        grid[0, WALL[0] : WALL[1]] = 1.0
        cell = (math.floor(2.3 + VELOCITY[0] * t), math.floor(3.1 + VELOCITY[1] * t))
        grid[0, cell[0], cell[1]] = 1.0
        grids.append(grid)
        cells.append(cell)
    return grids, cells


def _robot(row: int, column: int) -> torch.Tensor:
    return torch.tensor([[(column + 0.5) * CELL, (row + 0.5) * CELL]])


def _bounds(history: GridHistory, robot: torch.Tensor, hidden: bool = True) -> list[torch.Tensor]:
    return history.bounds_around(robot, (1, 2), cell_size=CELL, reach=4, track_radius=N, hidden=hidden)


def test_an_obstacle_seen_going_into_a_wall_is_followed_to_where_it_comes_out():
    grids, cells = _crossing(60)
    history = GridHistory(depth=8, carry=True, track_bins=8, walls=WALL_AFTER)
    out = next(t for t, (row, _) in enumerate(cells) if row >= WALL[1])  # its first grid out of the wall again
    hidden_from = next(t for t, (row, _) in enumerate(cells) if row >= WALL[0])
    robot = _robot(WALL[1] + 1, cells[out][1] + 2)  # just below the wall, beside where the obstacle comes out
    for t, grid in enumerate(grids[:out]):
        history.update(grid)
        bounds = _bounds(history, robot)
        if t >= hidden_from:  # in the wall: not in any grid, but in the hidden obstacles' bound
            assert history.hidden_bounds is not None
            assert history.hidden_bounds[0][0][cells[t + 1]]
            assert bounds[0][0][cells[t + 1]]
    plain = _bounds(history, robot, hidden=False)
    assert not plain[0][0][cells[out]]  # without them, it comes out of the wall unforeseen


def test_a_source_beside_a_wall_starts_from_the_carried_hulls():
    grids = []
    for t in range(WALL_AFTER + 12):  # an obstacle walking along row 19, right beside the wall
        grid = torch.zeros(1, N, N)
        grid[0, WALL[0] : WALL[1]] = 1.0
        grid[0, WALL[0] - 1, math.floor(2.3 + 0.5 * t)] = 1.0
        grids.append(grid)
    widths = {}
    for warm in (True, False):
        history = GridHistory(depth=8, carry=True, track_bins=8, walls=WALL_AFTER)
        history.warm_walls = warm
        for grid in grids:
            history.update(grid)
            bounds = _bounds(history, _robot(WALL[0] - 3, 12))
        assert bool(history._tracks.carried.any()) == warm
        widths[warm] = int(bounds[1].sum())
        column = math.floor(2.3 + 0.5 * (len(grids) + 1))  # two steps after the last grid
        assert bounds[1][0, WALL[0] - 1, column]  # sound for it either way
    assert widths[True] < widths[False]


def test_an_obstacle_stepping_out_of_a_wall_starts_from_its_hidden_box():
    grids, cells = _crossing(60)
    out = next(t for t, (row, _) in enumerate(cells) if row >= WALL[1])  # its first grid out of the wall again
    robot = _robot(WALL[1] + 2, cells[out][1])
    widths = {}
    for emerge in (True, False):
        history = GridHistory(depth=8, carry=True, track_bins=8, walls=WALL_AFTER)
        history.emerge = emerge
        for grid in grids[: out + 1]:
            history.update(grid)
            bounds = _bounds(history, robot)
        tracks = history._tracks
        source = (tracks.cells[:, 1:] == torch.tensor(cells[out])).all(1)
        assert bool(tracks.carried[source].all()) == emerge  # from the box it went in with, or from scratch
        assert bounds[0][0][cells[out + 1]] and bounds[1][0][cells[out + 2]]  # sound for it either way
        widths[emerge] = int(bounds[1].sum())
    assert widths[True] < widths[False]


def test_a_hidden_box_is_kept_for_its_life_alone():
    grids, cells = _crossing(60)
    hidden_from = next(t for t, (row, _) in enumerate(cells) if row >= WALL[0])
    out = next(t for t, (row, _) in enumerate(cells) if row >= WALL[1])
    robot = _robot(WALL[1] + 1, cells[out][1] + 2)
    life = 2
    assert out - hidden_from > life + 1  # it is in the wall longer than that
    kept = {}
    for limit in (None, life):
        history = GridHistory(depth=8, carry=True, track_bins=8, walls=WALL_AFTER)
        history.hidden_life = limit
        kept[limit] = []
        for grid in grids[:out]:
            history.update(grid)
            _bounds(history, robot)
            kept[limit].append(history.hidden_bounds is not None)
    assert all(kept[None][hidden_from:])  # followed all the way through the wall
    assert kept[life][hidden_from : hidden_from + life] == kept[None][hidden_from : hidden_from + life]
    assert not any(kept[life][hidden_from + life :])  # dropped after its life, none going in since


def test_a_bad_hidden_life_names_itself():
    grids, _ = _crossing(WALL_AFTER + 8)
    history = GridHistory(depth=8, carry=True, track_bins=8, walls=WALL_AFTER)
    history.hidden_life = 0
    with pytest.raises(ValueError, match="life"):
        for grid in grids:
            history.update(grid)
            _bounds(history, _robot(WALL[1] + 1, 5))


def test_hidden_obstacles_follow_their_robots():
    boxes = torch.tensor([[1.2, 1.4, 0.5, 0.5, 3.2, 3.4, 0.0, 0.0]]).repeat(3, 1)
    hidden = Hidden(torch.tensor([0, 2, 2]), boxes, torch.tensor([4, 5, 6]))
    part = hidden.rows(torch.tensor([False, False, True]))
    assert part.batch.tolist() == [0, 0] and len(part) == 2 and part.age.tolist() == [5, 6]
    kept = hidden.rows(torch.tensor([True, False, True]), renumber=False)
    assert kept.batch.tolist() == [0, 2, 2]
    (one,) = hidden.bound((1,), 3, 10)  # rows 1.7-1.9, columns 3.2-3.4 a step on
    assert one[0, 1, 3] and int(one[0].sum()) == 1 and not one[1].any() and one[2, 1, 3]


def test_a_restart_or_a_new_batch_forgets_the_hidden_obstacles():
    grids, cells = _crossing(40)
    history = GridHistory(depth=8, carry=True, track_bins=8, walls=WALL_AFTER)
    hidden_from = next(t for t, (row, _) in enumerate(cells) if row >= WALL[0])
    robot = _robot(WALL[1] + 1, cells[hidden_from][1])
    for grid in grids[: hidden_from + 2]:
        history.update(grid)
        _bounds(history, robot)
    assert history.hidden_bounds is not None
    history.restart(torch.tensor([0]))
    history.update(grids[hidden_from + 2])
    _bounds(history, robot)
    assert history.hidden_bounds is None


@pytest.mark.parametrize("make", [lambda: SafetyShield(TrackedPlanner(), hidden="yes"),
                                  lambda: TrackedPlanner(hidden=1)])  # fmt: skip
def test_bad_hidden_settings_name_themselves(make):
    with pytest.raises(ValueError, match="hidden"):
        make()


class _Straight:
    """Heads the same way whatever it sees (the shield's policy)."""

    def __init__(self, heading: float) -> None:
        self.heading = heading

    def reset(self, batch_size: int | None = None) -> None:
        pass

    def act(self, grid: torch.Tensor, position: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        return torch.full((grid.shape[0],), self.heading)


@pytest.mark.parametrize("hidden", [True, False])
def test_the_shield_keeps_clear_of_where_a_hidden_obstacle_comes_out(hidden):
    grids, cells = _crossing(60)
    out = next(t for t, (row, _) in enumerate(cells) if row >= WALL[1])
    robot = _robot(WALL[1] + 1, cells[out][1])  # a step below where it comes out, heading for that cell
    shield = SafetyShield(_Straight(-math.pi / 2), hidden=hidden)
    for grid in grids[:out]:
        heading = shield.act(grid, robot, robot)
    turned = not torch.allclose(heading, torch.tensor([-math.pi / 2]))
    assert turned == hidden
