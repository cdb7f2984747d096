"""TASK.md's step rules on hand-built maps."""

from __future__ import annotations

import math

import pytest
import torch

from aenav.task import NavConfig, NavTask
from aenav.task.obstacles import move_obstacles
from tests.helpers import empty_grid, state_at, step_once, task_on


def grid_with(*cells, n=40):
    grid = empty_grid(n)
    for i, j in cells:
        grid[i, j] = 1.0
    return grid


def events(result):
    return {
        name: bool(getattr(result, name)[0])
        for name in ("success", "collision", "out_of_map", "truncated", "terminated")
    }


# ----------------------------------------------------------------------------- order of the rules
def test_out_of_map_wins_over_collision():
    # From (0.05, 0.12) heading -2.2 rad the segment crosses occupied cell (0, 0) and ends at x < 0.
    task = task_on(grid_with((0, 0)))
    _, result = step_once(task, (0.05, 0.12), -2.2)
    assert events(result) == dict(success=False, collision=False, out_of_map=True, truncated=False, terminated=True)
    assert float(result.reward[0]) == -100.0


def test_collision_wins_over_goal():
    # The step ends on the target, inside occupied cell (10, 10).
    task = task_on(grid_with((10, 10)))
    _, result = step_once(task, (0.95, 1.05), 0.0, target=(1.05, 1.05))
    assert events(result)["collision"] and not events(result)["success"]
    assert float(result.reward[0]) == -100.0


def test_out_of_map_wins_over_goal():
    task = task_on(empty_grid())
    _, result = step_once(task, (0.05, 2.0), math.pi, target=(0.02, 2.0))
    assert events(result)["out_of_map"] and not events(result)["success"]


def test_goal_reached_within_radius():
    task = task_on(empty_grid())
    _, result = step_once(task, (1.0, 1.0), 0.0, target=(1.15, 1.0))  # ends 0.05 m away
    assert events(result) == dict(success=True, collision=False, out_of_map=False, truncated=False, terminated=True)
    assert float(result.reward[0]) == 100.0


def test_goal_radius_is_inclusive_and_measured_at_the_end_point():
    task = task_on(empty_grid())
    # Passing through the target but ending 0.15 m past it is not a success.
    _, result = step_once(task, (1.0, 1.0), 0.0, target=(1.0, 1.0))
    assert not events(result)["success"]


# ----------------------------------------------------------------------------- exact collision test
@pytest.mark.parametrize("inside_m", [5e-4, 1e-5, 0.0])
def test_corner_clip_collides(inside_m):
    # Occupied cell (10, 10) is [1.0, 1.1]²; a -45° step passes its corner (1, 1) by `inside_m` inside.
    task = task_on(grid_with((10, 10)))
    offset = inside_m * math.sqrt(2.0)
    _, result = step_once(task, (0.95, 1.05 + offset), -math.pi / 4)
    assert events(result)["collision"]


def test_corner_miss_by_a_hundredth_of_a_millimetre_is_free():
    task = task_on(grid_with((10, 10)))
    offset = -1e-5 * math.sqrt(2.0)
    _, result = step_once(task, (0.95, 1.05 + offset), -math.pi / 4)
    assert not events(result)["terminated"]
    # A sampled-point test would also pass here; the point is that the exact test is not inflated.


def test_diagonal_step_through_shared_corner_collides():
    # Cells (10, 11) and (11, 10) touch only at the corner (1.1, 1.1); the step from cell (10, 10)
    # to cell (11, 11) passes exactly through it.
    task = task_on(grid_with((10, 11), (11, 10)))
    _, result = step_once(task, (1.05, 1.05), math.pi / 4)
    assert events(result)["collision"]


def test_step_along_free_corridor_does_not_collide():
    task = task_on(grid_with((9, 10), (11, 10)))  # cells below and above row 10
    _, result = step_once(task, (0.95, 1.05), 0.0)  # stays at y = 1.05, strictly inside row 10
    assert not events(result)["terminated"]


def test_grazing_an_edge_collides():
    # Moving along y = 1.0, the bottom edge of occupied cell (10, 10): closed squares touch.
    task = task_on(grid_with((10, 10)))
    _, result = step_once(task, (0.95, 1.0), 0.0)
    assert events(result)["collision"]


def test_starting_inside_an_occupied_cell_collides():
    task = task_on(grid_with((10, 10)))
    _, result = step_once(task, (1.05, 1.05), 0.0)
    assert events(result)["collision"]


# ----------------------------------------------------------------------------- reward and truncation
def test_free_step_reward_is_minus_distance():
    task = task_on(empty_grid())
    _, result = step_once(task, (1.0, 1.0), 0.0, target=(3.0, 1.0))
    assert float(result.reward[0]) == pytest.approx(-1.9, abs=1e-6)


def test_rewards_come_from_config():
    task = task_on(empty_grid(), reward_goal=7.0, reward_out_of_map=-3.0)
    _, goal = step_once(task, (1.0, 1.0), 0.0, target=(1.1, 1.0))
    _, out = step_once(task, (0.05, 1.0), math.pi)
    assert float(goal.reward[0]) == 7.0 and float(out.reward[0]) == -3.0


def test_truncation_at_max_steps():
    task = task_on(empty_grid(), max_steps=5)
    state = state_at(task, (2.0, 2.0), (3.5, 3.5))
    for k in range(1, 6):
        state, result = task.step(state, torch.tensor([0.0 if k % 2 else math.pi]))
        assert bool(result.truncated[0]) == (k == 5)
        assert not bool(result.terminated[0])
    assert int(state.steps[0]) == 5


def test_terminal_event_on_last_step_is_not_truncation():
    task = task_on(empty_grid(), max_steps=1)
    _, result = step_once(task, (1.0, 1.0), 0.0, target=(1.1, 1.0))
    assert events(result)["success"] and not events(result)["truncated"]


def test_heading_is_wrapped_and_any_real_is_accepted():
    task = task_on(empty_grid())
    a, _ = step_once(task, (2.0, 2.0), 0.3)
    b, _ = step_once(task, (2.0, 2.0), 0.3 + 6 * math.pi)
    assert torch.allclose(a.position, b.position, atol=1e-5)


# ----------------------------------------------------------------------------- obstacles and reset
def test_random_maps_obstacle_counts_and_free_start_target():
    cfg = NavConfig()
    task = NavTask(cfg, seed=3)
    state = task.reset(2000)
    counts = state.grid.flatten(1).sum(1)
    assert counts.min() >= 1 and counts.max() <= 99
    assert abs(counts.mean().item() - 50.0) < 2.0  # K uniform in [1, 99]
    for point in (state.position, state.target):
        ij = torch.floor(point / cfg.cell_size).long()
        assert (state.grid[torch.arange(2000), ij[:, 1], ij[:, 0]] == 0).all()
    assert ((state.position - state.target).norm(dim=-1) >= 1.0).all()


def test_obstacle_cells_are_uniform():
    task = NavTask(NavConfig(grid_size=10, min_obstacles=5, max_obstacles=5), seed=0)
    frequency = task.reset(20000).grid.mean(0)  # each cell occupied with probability 5/100
    assert frequency.min() > 0.04 and frequency.max() < 0.06


def test_default_obstacle_ranges_follow_task_md():
    assert NavConfig(grid_size=40).k_max == 99
    assert NavConfig(grid_size=20).k_max == 24
    assert NavConfig(grid_size=10).k_max == 5


def test_moving_start_has_a_free_neighbourhood():
    task = NavTask(NavConfig(moving=True), seed=1)
    state = task.reset(1000)
    ij = torch.floor(state.position / task.config.cell_size).long()
    padded = torch.nn.functional.pad(state.grid, (1, 1, 1, 1))
    rows = torch.arange(1000)
    for di in range(3):
        for dj in range(3):
            assert (padded[rows, ij[:, 1] + di, ij[:, 0] + dj] == 0).all()


def test_moving_obstacles_respect_v_max_and_stay_in_the_map():
    cfg = NavConfig(moving=True, v_max=1.0)
    task = NavTask(cfg, seed=2)
    state = task.reset(64)
    speeds = state.velocities.norm(dim=-1)
    for _ in range(300):
        previous = state.obstacles
        state, _ = task.step(state, torch.zeros(64))
        assert (state.velocities.norm(dim=-1) - speeds).abs().max() < 1e-5  # reflection keeps speed
        assert ((state.obstacles - previous).norm(dim=-1) <= cfg.v_max * cfg.dt + 1e-5).all()
        assert (state.obstacles >= 0).all() and (state.obstacles <= cfg.map_size).all()
    assert speeds.max() <= cfg.v_max


def test_obstacle_reflects_at_the_border():
    centres = torch.tensor([[[3.95, 2.0], [0.02, 0.05]]])
    velocities = torch.tensor([[[1.0, 0.0], [-0.5, -1.0]]])
    position, velocity = move_obstacles(centres, velocities, 0.1, 4.0)
    assert torch.allclose(position, torch.tensor([[[3.95, 2.0], [0.03, 0.05]]]), atol=1e-6)
    assert torch.allclose(velocity, torch.tensor([[[-1.0, 0.0], [0.5, 1.0]]]))


def test_moving_grid_is_rebuilt_from_obstacle_centres():
    task = NavTask(NavConfig(moving=True), seed=4)
    state = task.reset(8)
    state, _ = task.step(state, torch.zeros(8))
    ij = torch.floor(state.obstacles / task.config.cell_size).long().clamp(0, 39)
    for b in range(8):
        cells = {(int(i), int(j)) for (j, i), a in zip(ij[b], state.active[b], strict=True) if a}
        assert {tuple(x) for x in state.grid[b].nonzero().tolist()} == cells


def test_user_maps_cycle_in_order():
    grids = torch.zeros(3, 10, 10)
    for k in range(3):
        grids[k, 0, k] = 1.0
    task = NavTask(NavConfig(grid_size=10), maps=grids, seed=0)
    first = task.reset(4)
    assert [int(g[0].argmax()) for g in first.grid] == [0, 1, 2, 0]
    second = task.reset(2)
    assert [int(g[0].argmax()) for g in second.grid] == [1, 2]


def test_reset_rows_leaves_other_rows_untouched():
    task = NavTask(NavConfig(), seed=0)
    state = task.reset(6)
    state, _ = task.step(state, torch.zeros(6))
    mask = torch.tensor([False, True, False, False, True, False])
    new = task.reset_rows(state, mask)
    keep = ~mask
    for name in ("grid", "position", "target", "steps"):
        assert torch.equal(getattr(new, name)[keep], getattr(state, name)[keep])
    assert (new.steps[mask] == 0).all() and not torch.equal(new.position[mask], state.position[mask])


def test_state_is_never_written_in_place():
    task = NavTask(NavConfig(moving=True), seed=0)
    state = task.reset(4)
    before = {k: getattr(state, k).clone() for k in ("grid", "position", "obstacles")}
    task.step(state, torch.zeros(4))
    task.reset_rows(state, torch.tensor([True, False, True, False]))
    for key, value in before.items():
        assert torch.equal(getattr(state, key), value)
