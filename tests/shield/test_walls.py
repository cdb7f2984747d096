"""Walls under moving obstacles: which still cells are taken for walls, and what that opens."""

from __future__ import annotations

import math

import pytest
import torch

import aenav.shield.walls as walls_module
from aenav.evaluation import rollout
from aenav.planners import TrackedPlanner
from aenav.shield import SafetyShield
from aenav.shield.history import GridHistory
from aenav.shield.walls import EARLY_AFTER, EARLY_RUN, GROW, JOINED, RUN, WALL_AFTER, wall_cells
from aenav.task import NavConfig, NavTask

N = 40


def _still(*cells: tuple[int, slice | int, slice | int]) -> torch.Tensor:
    still = torch.zeros(1, 10, 10, dtype=torch.bool)
    for _, rows, cols in cells:
        still[0, rows, cols] = True
    return still


def test_a_run_is_a_wall_and_a_scattered_cell_is_not():
    still = _still((0, 2, slice(1, 1 + RUN)), (0, 7, 7))
    walls = wall_cells(still)[0]
    assert walls[2, 1 : 1 + RUN].all()
    assert not walls[7, 7]
    assert not wall_cells(_still((0, 5, slice(4, 4 + RUN - 1))))[0].any()  # short of a run, on a map without one


def test_a_piece_ending_on_the_border_and_a_stub_joined_to_a_wall_are_walls():
    still = _still((0, 5, slice(0, RUN - 1)), (0, 2, slice(3, 3 + RUN)), (0, 3, 3 + RUN))
    walls = wall_cells(still)[0]
    assert walls[5, : RUN - 1].all()  # the border's cell beyond makes the run
    assert walls[3, 3 + RUN]  # diagonal to the run's end: joined
    assert not wall_cells(_still((0, 8, slice(0, RUN - 2))))[0].any()


def test_where_a_map_has_walls_its_short_pieces_are_walls_and_lone_still_cells_are_not():
    # a wall, a piece of three between two doors, an L of three, a pair and a lone cell (off the border)
    pieces = ((0, 1, slice(2, 2 + RUN)), (0, 3, slice(4, 7)), (0, 6, 2), (0, 6, 3), (0, 7, 2), (0, 8, slice(6, 8)),
              (0, 5, 8))  # fmt: skip
    walls = wall_cells(_still(*pieces))[0]
    assert walls[3, 4:7].all() and walls[6, 2:4].all() and walls[7, 2]
    assert not walls[8, 6:8].any() and not walls[5, 8]
    without_run = wall_cells(_still(*pieces[1:]))[0]  # no run of RUN: a map of obstacles, none of them a wall
    assert not without_run.any()


def _walls_by_hand(still: torch.Tensor, gate: int) -> torch.Tensor:
    """:func:`wall_cells` of one map ``[N, N]``, cell by cell as its docstring says."""
    n = still.shape[0]

    def at(i: int, j: int) -> bool:  # the ring of cells beyond the border counts as still, and nothing further
        inside = 0 <= i < n and 0 <= j < n
        return bool(still[i, j]) if inside else -1 <= i <= n and -1 <= j <= n

    def in_run(i: int, j: int, run: int) -> bool:
        along = ((0, 1), (1, 0))
        return any(all(at(i + (s + k) * di, j + (s + k) * dj) for k in range(run))
                   for di, dj in along for s in range(-run + 1, 1))  # fmt: skip

    cells = [(i, j) for i in range(n) for j in range(n) if still[i, j]]
    walls = {c for c in cells if in_run(*c, RUN)}
    if not any(in_run(*c, gate) for c in cells):
        walls = set()
    if walls and JOINED is not None:
        near = [(di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1) if di or dj]
        walls |= {(i, j) for i, j in cells if sum(at(i + di, j + dj) for di, dj in near) >= JOINED}
    for _ in range(GROW):
        walls |= {(i, j) for i, j in cells if any((i + di, j + dj) in walls for di in (-1, 0, 1) for dj in (-1, 0, 1))}
    out = torch.zeros(n, n, dtype=torch.bool)
    for c in walls:
        out[c] = True
    return out


@pytest.mark.parametrize("gate", [RUN, EARLY_RUN])
def test_the_walls_are_the_cells_that_the_rules_name_on_random_maps(gate):
    generator = torch.Generator().manual_seed(0)
    still = torch.rand(24, 12, 12, generator=generator) < torch.linspace(0.05, 0.7, 24)[:, None, None]
    still[:6, 5, :] = True  # some maps with a long wall
    walls = wall_cells(still, gate=gate)
    for b in range(len(still)):
        assert torch.equal(walls[b], _walls_by_hand(still[b], gate)), b


def test_still_cells_that_are_not_bool_are_refused_by_name():
    with pytest.raises(TypeError, match=r"still must be a bool tensor, got torch\.float32"):
        wall_cells(torch.ones(1, 10, 10))


def test_without_joined_pieces_only_the_runs_are_walls(monkeypatch):
    monkeypatch.setattr(walls_module, "JOINED", None)
    walls = wall_cells(_still((0, 1, slice(2, 2 + RUN)), (0, 3, slice(4, 7))))[0]
    assert walls[1, 2 : 2 + RUN].all() and not walls[3].any()


def _room_grids(steps: int, door: tuple[int, int] = (18, 20)) -> list[torch.Tensor]:
    """A wall along row 20 with a door at columns ``door``, and one obstacle sliding along row 5 (so the map moves)."""
    grids = []
    for t in range(steps):
        grid = torch.zeros(1, N, N)
        grid[0, 20] = 1.0
        grid[0, 20, door[0] : door[1]] = 0.0
        grid[0, 5, 2 + t] = 1.0
        grids.append(grid)
    return grids


def _history(walls: int | None, grids: list[torch.Tensor]) -> GridHistory:
    history = GridHistory(depth=8, carry=True, walls=walls)
    for grid in grids:
        history.update(grid)
    return history


def test_walls_come_after_enough_grids_and_only_of_cells_still_since_the_first():
    grids = _room_grids(WALL_AFTER + 2)
    for grid in grids[1:]:
        grid[0, 30, 5:15] = 1.0  # a wall's shape, but free in the first grid
    history = GridHistory(depth=8, walls=WALL_AFTER)
    history.early_run = None  # runs of four alone (the room's wall is long enough for the early rule)
    for k, grid in enumerate(grids, 1):
        history.update(grid)
        assert (history.walls is not None) == (k >= WALL_AFTER)
    assert history.walls[0, 20, :18].all() and history.walls[0, 20, 20:].all()
    assert not history.walls[0, 30].any() and not history.walls[0, 5].any()
    history.restart(torch.tensor([0]))
    assert history.walls is None  # a new episode has seen no grid of its own


def test_a_robot_found_without_walls_is_not_looked_at_again_until_its_next_episode():
    room = _room_grids(3 * WALL_AFTER)
    grids = []
    for t, walled in enumerate(room):  # robot 0 in the room, robot 1 among obstacles that never line up
        scattered = torch.zeros(1, N, N)
        scattered[0, 8, 3 + t % 30] = scattered[0, 30, 35 - t % 30] = 1.0
        grids.append(torch.cat((walled, scattered)))
    history = GridHistory(depth=8, walls=WALL_AFTER)
    history.early_run = None  # the cache is for the runs of four, the last rule
    for k, grid in enumerate(grids, 1):
        if k == 2 * WALL_AFTER:  # robot 1 starts an episode on the room's map: its walls come after as many grids
            history.restart(torch.tensor([1]))
        history.update(grid if k < 2 * WALL_AFTER else torch.cat((grid[:1], grid[:1])))
        fresh_ago = k - 2 * WALL_AFTER + 1 if k >= 2 * WALL_AFTER else k
        walls = history.walls
        assert (walls is not None) == (k >= WALL_AFTER)  # robot 0's
        if walls is not None:  # what wall_cells makes of every robot's still cells, wall-free ones looked at or not
            assert torch.equal(walls, wall_cells(history._still & (history._seen >= WALL_AFTER)[:, None, None]))
            assert bool(walls[1].any()) == (k >= 2 * WALL_AFTER and fresh_ago >= WALL_AFTER)
        assert history._wall_free[:, 0].tolist() == [False, WALL_AFTER <= k < 2 * WALL_AFTER]


def test_a_robot_found_without_a_long_run_is_not_looked_at_early_again_until_its_next_episode():
    steps = WALL_AFTER + EARLY_AFTER + 2
    grids = []
    for t in range(steps):  # robot 0 beside a long run (walls early), robot 1 among obstacles that never line up
        grid = torch.zeros(2, N, N)
        grid[0, 20, 5 : 5 + EARLY_RUN] = grid[0, 5, 2 + t] = 1.0
        grid[1, 8, 3 + t] = grid[1, 30, 35 - t] = 1.0
        grids.append(grid)
    history = GridHistory(depth=8, walls=WALL_AFTER)
    restart = WALL_AFTER // 2  # robot 1 starts an episode on robot 0's map: its walls come as early
    for k, grid in enumerate(grids, 1):
        if k == restart:
            history.restart(torch.tensor([1]))
        history.update(grid if k < restart else torch.cat((grid[:1], grid[:1])))
        seen = history._seen
        walls = history.walls
        early = (seen >= EARLY_AFTER) & (seen < WALL_AFTER)
        made = wall_cells(history._still & early[:, None, None], gate=EARLY_RUN)  # every robot looked at
        made |= wall_cells(history._still & (seen >= WALL_AFTER)[:, None, None])
        assert walls is not None and torch.equal(walls, made) if k >= EARLY_AFTER else walls is None, k
        assert history._wall_free[:, 1].tolist() == [False, EARLY_AFTER <= k < restart], k


@pytest.mark.parametrize("length", [EARLY_RUN - 1, EARLY_RUN])
def test_a_long_run_makes_walls_early_and_a_short_one_waits(length):
    grids = []
    for t in range(WALL_AFTER + 1):  # a run of ``length`` still cells, a piece of three, and one obstacle sliding along
        grid = torch.zeros(1, N, N)
        grid[0, 20, 5 : 5 + length] = grid[0, 30, 10:13] = grid[0, 5, 2 + t] = 1.0
        grids.append(grid)
    history = GridHistory(depth=8, walls=WALL_AFTER)
    for k, grid in enumerate(grids, 1):
        history.update(grid)
        early = k >= EARLY_AFTER and length >= EARLY_RUN
        assert (history.walls is not None) == (early or k >= WALL_AFTER), k
        if history.walls is not None:  # the map's walls at once: its short piece too
            assert history.walls[0, 20, 5 : 5 + length].all() and history.walls[0, 30, 10:13].all()
            assert int(history.walls.sum()) == length + 3


def test_a_map_that_stays_has_no_walls():
    history = GridHistory(depth=8, settle=1, walls=WALL_AFTER)
    for _ in range(WALL_AFTER + 2):
        history.update(_room_grids(1)[0])  # the same grid each time: nothing moves
    assert not history.moving.any() and history.walls is None


def test_without_walls_a_door_beside_a_wall_is_shut_and_with_them_open():
    grids = _room_grids(WALL_AFTER + 2)
    position = torch.tensor([[1.85, 1.85]])  # row 18, column 18: below the door
    for walls, door_held in ((None, True), (WALL_AFTER, False)):
        bounds = _history(walls, grids).bounds_around(position, (1, 2, 3), cell_size=0.1, reach=5)
        # the wall's end may slide into the door (a file of obstacles along it), unless it is a wall
        assert bool(bounds[0][0, 20, 18] | bounds[2][0, 20, 19]) == door_held
        assert all(b[0, 20, 13:18].all() and b[0, 20, 20:24].all() for b in bounds)  # the wall itself stays


def test_the_tracked_planner_heads_for_the_door_not_into_the_wall():
    grids = _room_grids(WALL_AFTER + 2, door=(35, 37))
    position, target = torch.tensor([[0.55, 1.55]]), torch.tensor([[0.55, 2.55]])  # the target is behind the wall
    headings = {}
    for walls in (None, WALL_AFTER):
        planner = TrackedPlanner(walls=walls)
        for grid in grids:
            heading = planner.act(grid, position, target)
        headings[walls] = float(heading)
    assert math.sin(headings[None]) > 0.7  # the straight line: north, into the wall
    assert math.cos(headings[WALL_AFTER]) > 0.5  # down the field over the walls: east, towards the door


def test_where_no_wall_is_inferred_the_headings_are_those_without_walls():
    config = NavConfig(moving=True, v_max=1.0)
    runs = []
    for walls in (None, WALL_AFTER):
        planner = SafetyShield(TrackedPlanner(walls=walls), walls=walls)
        runs.append(rollout(NavTask(config, seed=5), planner, 16, record_obstacles=False))
    assert torch.equal(runs[0].path, runs[1].path)


@pytest.mark.parametrize("walls", [0, -1, 2.5, True])
def test_bad_wall_settings_name_themselves(walls):
    with pytest.raises(ValueError, match="walls"):
        GridHistory(depth=8, walls=walls)
