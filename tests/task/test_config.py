"""Impossible parameters fail at construction with the parameter's name and value."""

from __future__ import annotations

import pytest
import torch

from aenav.envs import NavEnv, NavGymEnv
from aenav.task import NavConfig, NavTask


@pytest.mark.parametrize(
    "field, value",
    [
        ("grid_size", 0),
        ("grid_size", -3),
        ("grid_size", 2.5),
        ("max_obstacles", 1600),
        ("max_obstacles", 1599),
        ("max_obstacles", -1),
        ("min_obstacles", 200),
        ("v_max", -0.5),
        ("step_size", 0.0),
        ("step_size", -0.1),
        ("goal_radius", 0.0),
        ("goal_radius", -1.0),
        ("dt", 0.0),
        ("map_size", float("nan")),
        ("max_steps", 0),
        ("min_start_target_distance", 10.0),
        ("v_max", float("inf")),
        ("still_fraction", -0.1),
        ("still_fraction", 0.3),  # needs moving=true
    ],
)
def test_bad_parameter_names_itself(field, value):
    with pytest.raises(ValueError) as err:
        NavConfig(**{field: value})
    message = str(err.value)
    assert field in message and (str(value) in message or repr(value) in message)


def test_the_same_checks_guard_every_entry_point():
    with pytest.raises(ValueError, match="grid_size"):
        NavEnv(grid_size=0)
    with pytest.raises(ValueError, match="v_max"):
        NavGymEnv(v_max=-1.0)
    with pytest.raises(ValueError, match="batch_size"):
        NavEnv(batch_size=0)


def test_defaults_are_task_md():
    cfg = NavConfig()
    assert (cfg.grid_size, cfg.map_size, cfg.step_size, cfg.goal_radius, cfg.max_steps) == (
        40,
        4.0,
        0.1,
        0.1,
        200,
    )
    assert (cfg.v_max, cfg.dt, cfg.min_start_target_distance, cfg.k_min, cfg.k_max) == (1.0, 0.1, 1.0, 1, 99)


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_action_raises(bad):
    env = NavEnv(batch_size=3, seed=0)
    td = env.reset()
    td["action"] = torch.tensor([[0.0], [bad], [1.0]])
    with pytest.raises(ValueError, match="non-finite"):
        env.step(td)


def test_wrong_action_shape_raises():
    task = NavTask(NavConfig(), seed=0)
    state = task.reset(4)
    with pytest.raises(ValueError, match="shape"):
        task.step(state, torch.zeros(3))


def test_gym_non_finite_action_raises():
    env = NavGymEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="non-finite"):
        env.step([float("nan")])


def test_moving_with_user_maps_is_refused():
    with pytest.raises(ValueError, match="moving"):
        NavTask(NavConfig(moving=True), maps=torch.zeros(40, 40))


def test_still_episodes_keep_their_obstacles_where_they_are():
    """``still_fraction``: that share of moving-map episodes has obstacles that never move; without
    it, the episodes are those drawn before the option existed (no extra draw)."""
    task = NavTask(NavConfig(moving=True, still_fraction=0.5), seed=0)
    state = task.reset(64)
    still = (state.velocities.norm(dim=-1) == 0).all(1)
    assert 0 < still.sum() < 64
    grid = state.grid.clone()
    for _ in range(5):
        state, _ = task.step(state, torch.zeros(64))
    assert torch.equal(state.grid[still], grid[still]) and not torch.equal(state.grid[~still], grid[~still])
    with pytest.raises(ValueError, match="still_fraction must be in"):
        NavConfig(moving=True, still_fraction=1.5)
    plain, zero = (
        NavTask(NavConfig(moving=True, **extra), seed=3).reset(16) for extra in ({}, {"still_fraction": 0.0})
    )
    assert torch.equal(plain.velocities, zero.velocities) and torch.equal(plain.grid, zero.grid)
