"""The training-map generators (``env.map_kind``): the maps they draw, the episodes on them (free,
reachable start and target pairs; walls kept under moving obstacles), seeds, resumes and bad values."""

from __future__ import annotations

import math

import pytest
import torch

from aenav.task import NavConfig, NavTask
from aenav.task.generators import MAP_KINDS, draw_walls
from aenav.task.octile import cell_of, distance_field, reachable_from

GENERATED = [k for k in MAP_KINDS if k != "scatter"]


def _walls(kind, seed, batch=64, n=40):
    return draw_walls(kind, batch, n, generator=torch.Generator().manual_seed(seed), device="cpu")


@pytest.mark.parametrize("kind", GENERATED)
@pytest.mark.parametrize("n", [10, 20, 40])
def test_each_generator_draws_walls_that_leave_room(kind, n):
    walls = _walls(kind, 0, n=n)
    assert walls.shape == (64, n, n) and walls.dtype == torch.bool
    density = walls.float().mean((1, 2))
    assert (density < 0.5).all()  # mostly free, every map
    assert density.mean() > 0.01  # not empty either
    assert torch.equal(walls, _walls(kind, 0, n=n))  # a seed reproduces its maps
    assert not torch.equal(walls, _walls(kind, 1, n=n))


def test_rooms_and_mazes_connect_every_free_cell():
    for kind in ("rooms", "mazes"):
        walls = _walls(kind, 3)
        free = ~walls.flatten(1)
        first = free.float().argmax(1)
        assert torch.equal(reachable_from(walls.float(), first), free), kind


def test_mixed_draws_each_kind():
    walls = _walls("mixed", 0, batch=256)
    empty = ~walls.flatten(1).any(1)
    assert 0.1 < empty.float().mean() < 0.35  # scatter maps: a fifth, no walls


@pytest.mark.parametrize("seed", range(3))
def test_reachable_from_is_where_the_distance_field_is_finite(seed):
    gen = torch.Generator().manual_seed(seed)
    grid = torch.maximum(_walls("mixed", seed).float(), (torch.rand(64, 40, 40, generator=gen) < 0.25).float())
    cell = torch.randint(0, 1600, (64,), generator=gen)
    expected = torch.isfinite(distance_field(grid, cell)).flatten(1)
    assert torch.equal(reachable_from(grid, cell), expected)


@pytest.mark.parametrize("kind", GENERATED)
@pytest.mark.parametrize("moving", [False, True])
def test_episodes_start_and_end_free_apart_and_joined(kind, moving):
    cfg = NavConfig(map_kind=kind, moving=moving)
    task = NavTask(cfg, seed=0)
    state = task.reset(300)  # more than one chunk
    n, c = cfg.grid_size, cfg.cell_size
    start, target = cell_of(state.position, c, n), cell_of(state.target, c, n)
    occupied = state.grid.flatten(1) > 0.5
    rows = torch.arange(300)
    assert not occupied[rows, start].any() and not occupied[rows, target].any()
    assert ((state.position - state.target).norm(dim=-1) >= cfg.min_start_target_distance).all()
    routes = state.walls if moving else state.grid  # moving obstacles pass; walls stay
    assert torch.isfinite(distance_field(routes, target).flatten(1)[rows, start]).all()
    if moving:
        assert state.walls.shape == (300, n, n) and state.walls.any()
        for _ in range(5):  # walls stay in the grid while the obstacles move over them
            state, _ = task.step(state, torch.zeros(300))
            assert (state.grid >= state.walls).all()
    else:
        assert state.walls.numel() == 0


def test_episodes_follow_the_seed_not_the_reset_sizes():
    cfg = NavConfig(map_kind="mixed", moving=True)
    a, b = NavTask(cfg, seed=5), NavTask(cfg, seed=5)
    whole = a.reset(300)
    parts = [b.reset(k) for k in (1, 7, 200, 92)]
    assert torch.equal(torch.cat([p.grid for p in parts]), whole.grid)
    assert torch.equal(torch.cat([p.target for p in parts]), whole.target)
    assert not torch.equal(NavTask(cfg, seed=6).reset(300).grid, whole.grid)


def test_a_resumed_sampler_draws_the_same_episodes():
    cfg = NavConfig(map_kind="rooms")
    task = NavTask(cfg, seed=1)
    task.reset(100)
    saved = task.sampler_state()
    expected = task.reset(200)  # crosses into the next chunk
    other = NavTask(cfg, seed=99)
    other.load_sampler_state(saved)
    got = other.reset(200)
    assert torch.equal(got.grid, expected.grid) and torch.equal(got.position, expected.position)


def test_scatter_maps_are_the_papers_unchanged():
    """map_kind=scatter (the default) draws exactly what the task drew before generators existed."""
    a, b = NavTask(NavConfig(), seed=3), NavTask(NavConfig(map_kind="scatter"), seed=3)
    sa, sb = a.reset(16), b.reset(16)
    assert torch.equal(sa.grid, sb.grid) and sa.walls.numel() == 0
    assert a.sampler_state().keys() == {"generator", "next_map"}


def test_bad_map_kind_and_user_maps_are_refused():
    with pytest.raises(ValueError, match=r"map_kind must be one of .*got 'room'"):
        NavConfig(map_kind="room")
    with pytest.raises(ValueError, match=r"map_kind='rooms'.*user maps"):
        NavTask(NavConfig(map_kind="rooms", grid_size=10), maps=torch.zeros(10, 10))


def test_generated_maps_keep_the_obstacle_count_rule():
    cfg = NavConfig(map_kind="rooms", moving=True)
    state = NavTask(cfg, seed=0).reset(64)
    counts = state.active.sum(1)
    assert (counts >= cfg.k_min).all() and (counts <= cfg.k_max).all()
    assert math.isclose(cfg.cell_size, 0.1)
