"""Baselines on hand-made maps, in the Policy API's conventions."""

from __future__ import annotations

import math

import pytest
import torch

from aenav.evaluation import rollout
from aenav.planners import AStarPlanner, PotentialField, StraightLine
from aenav.task import NavConfig, NavTask

BASELINES = [StraightLine(), AStarPlanner(), PotentialField()]


@pytest.mark.parametrize("policy", BASELINES, ids=lambda p: p.name)
def test_empty_map_heading_points_at_the_target(policy):
    grid = torch.zeros(3, 40, 40)
    position = torch.tensor([[1.05, 1.05], [2.0, 3.0], [3.5, 0.5]])
    target = torch.tensor([[3.05, 1.05], [2.0, 1.0], [0.5, 3.5]])
    policy.reset(3)
    heading = policy.act(grid, position, target)
    expected = torch.atan2(target[:, 1] - position[:, 1], target[:, 0] - position[:, 0])
    assert torch.allclose(heading, expected, atol=0.05)


def walled(gap: bool) -> torch.Tensor:
    """A wall across x = 2.0–2.1 m (column 20), with a gap at the top when ``gap``."""
    grid = torch.zeros(40, 40)
    grid[:, 20] = 1.0
    if gap:
        grid[34:37, 20] = 0.0
    return grid


def run_from(policy, grid, start, target, max_steps=200):
    task = NavTask(NavConfig(max_steps=max_steps), maps=grid, seed=0)
    state = task.reset(1)
    state = type(state)(**{**state.__dict__, "position": torch.tensor([start]), "target": torch.tensor([target])})
    policy.reset(1)
    for _ in range(max_steps):
        state, result = task.step(state, policy.act(state.grid, state.position, state.target))
        for name in ("success", "collision", "out_of_map", "truncated"):
            if bool(getattr(result, name)[0]):
                return name
    return "truncated"


def test_astar_goes_through_the_gap_and_straight_line_hits_the_wall():
    grid = walled(gap=True)
    assert run_from(AStarPlanner(), grid, (1.0, 1.0), (3.0, 1.0)) == "success"
    assert run_from(StraightLine(), grid, (1.0, 1.0), (3.0, 1.0)) == "collision"


def test_axis_order_with_an_asymmetric_map():
    # Occupied cells in row 10 (y = 1.0–1.1), columns 5..30: a horizontal wall. Going up from
    # below it, A* must swerve; a transposed grid would see a vertical wall and not block.
    grid = torch.zeros(40, 40)
    grid[10, 5:31] = 1.0
    assert run_from(StraightLine(), grid, (1.55, 0.5), (1.55, 2.0)) == "collision"
    assert run_from(AStarPlanner(), grid, (1.55, 0.5), (1.55, 2.0)) == "success"


def test_unreachable_target_makes_astar_head_straight():
    grid = walled(gap=False)
    heading = AStarPlanner().act(grid[None], torch.tensor([[1.0, 1.0]]), torch.tensor([[3.0, 2.0]]))
    assert math.isclose(float(heading), math.atan2(1.0, 2.0), abs_tol=1e-5)


def test_astar_solves_random_static_maps():
    episodes = rollout(NavTask(NavConfig(), seed=7), AStarPlanner(), 100)
    assert episodes.rates()["success"] >= 0.95
