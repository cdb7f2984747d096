"""SafetyShield: the task's own collision rule, asked before each step."""

from __future__ import annotations

import json

import pytest
import torch

from aenav.evaluate import main as evaluate_main
from aenav.evaluation import rollout
from aenav.evaluation.metrics import episode_metrics, latency
from aenav.evaluation.policies import load_policy
from aenav.planners import StraightLine
from aenav.shield import SafetyShield
from aenav.task import NavConfig, NavTask


def test_no_collision_on_static_maps_where_the_straight_line_collides():
    task = NavTask(NavConfig(), seed=3)
    plain = episode_metrics(rollout(task, StraightLine(), 300, record_obstacles=False), task.config)
    task = NavTask(NavConfig(), seed=3)  # the same episodes
    shielded = episode_metrics(rollout(task, SafetyShield(StraightLine()), 300, record_obstacles=False), task.config)
    assert plain["collision"] > 0.1
    assert shielded["collision"] == 0.0 and shielded["out_of_map"] == 0.0
    assert shielded["success"] > plain["success"]


def test_safe_headings_pass_through_unchanged():
    grid = torch.zeros(4, 40, 40)
    position = torch.tensor([[1.0, 1.0], [2.0, 2.0], [3.0, 1.0], [0.5, 3.5]])
    target = torch.tensor([[3.0, 3.0], [0.5, 2.0], [3.0, 3.5], [3.5, 0.5]])
    policy = StraightLine()
    assert torch.equal(SafetyShield(policy).act(grid, position, target), policy.act(grid, position, target))


def test_the_turn_is_the_smallest_safe_one():
    grid = torch.zeros(1, 40, 40)
    grid[0, 10, 11] = 1.0  # the cell straight ahead (east) of a robot at (1.05, 1.05)
    position, target = torch.tensor([[1.05, 1.05]]), torch.tensor([[3.05, 1.05]])
    shield = SafetyShield(StraightLine(), candidates=36)
    shield.act(grid, position, target)  # the first look allows for moving obstacles
    heading = shield.act(grid, position, target)  # the grid stayed: a static map
    # The segment clears the closed square only above 45° (at x = 1.1 it must be above y = 1.1): 50°.
    assert heading.abs().item() == pytest.approx(2 * torch.pi / 36 * 5, abs=1e-5)


def test_an_unchanged_grid_is_checked_as_it_is():
    """Until the grid is seen to stay, obstacles may move; once it stays, only real cells count."""
    grid = torch.zeros(1, 40, 40)
    grid[0, 12, 11] = 1.0  # two rows up, one column ahead: the plain step east is safe
    position, target = torch.tensor([[1.05, 1.05]]), torch.tensor([[3.05, 1.05]])
    shield = SafetyShield(StraightLine())
    shield.reset(1)
    assert shield.act(grid, position, target).item() != 0.0  # first look: it might move next to the path
    assert shield.act(grid, position, target).item() == 0.0  # it stayed: a static map


def _approach(lookahead: bool) -> float:
    """An obstacle coming west along the robot's row, two cells beyond the end of its step east."""
    position, target = torch.tensor([[1.05, 1.05]]), torch.tensor([[3.05, 1.05]])
    frames = [torch.zeros(1, 40, 40) for _ in range(3)]
    for frame, column in zip(frames, (15, 14, 13), strict=True):
        frame[0, 10, column] = 1.0
    shield = SafetyShield(StraightLine(), lookahead=lookahead)
    shield.reset(1)
    for frame in frames:
        heading = shield.act(frame, position, target).item()
    return heading


def test_lookahead_keeps_the_robot_from_ending_where_an_obstacle_can_arrive():
    assert _approach(lookahead=False) == 0.0  # the step itself is safe
    assert _approach(lookahead=True) != 0.0  # but the obstacle may enter its end cell next


@pytest.mark.parametrize("kwargs, match", [({"candidates": 1}, "candidates"), ({"lookahead": 1}, "lookahead"),
                                           ({"candidates": True}, "candidates")])  # fmt: skip
def test_bad_settings_name_themselves(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SafetyShield(StraightLine(), **kwargs)


def test_moving_obstacles_collide_less_with_the_lookahead():
    rates = {}
    for lookahead in (False, True):
        task = NavTask(NavConfig(moving=True, v_max=1.0), seed=11)
        done = rollout(task, SafetyShield(StraightLine(), lookahead=lookahead), 200, record_obstacles=False)
        rates[lookahead] = episode_metrics(done, task.config)["collision"]
    assert rates[True] < rates[False]


def test_evaluate_takes_shielded_policies(tmp_path):
    evaluate_main(["--policy", "straight,shield:straight,shield1:straight,shield_untracked:straight", "--suites",
                   "static", "--episodes", "50", "--out", str(tmp_path)])  # fmt: skip
    static = json.loads((tmp_path / "eval.json").read_text())["suites"]["static"]
    assert set(static) == {"straight", "straight+shield", "straight+shield1", "straight+shield_untracked"}
    assert static["straight+shield"]["collision"] == 0.0
    assert static["straight+shield_untracked"] == static["straight+shield"]  # static maps: tracking changes nothing


def test_the_shield_specs_choose_the_bound():
    specs = ("shield", "shield1", "shield_untracked", "shield_hull")
    shields = {spec: load_policy(f"{spec}:straight")[1] for spec in specs}
    assert [(s.history.depth, s.history.carry, s.lookahead) for s in shields.values()] == [
        (8, True, True), (8, True, False), (3, False, True), (8, True, True)]  # fmt: skip
    assert shields["shield_hull"].history.track_bins is None
    name, hull = load_policy("shield_hull:predictive_tracked", track_bins=8)  # the spec's own bound wins
    assert name == "predictive_tracked+shield_hull" and hull.history.track_bins is None
    assert hull.policy.history.track_bins == 8


def test_a_robot_next_to_a_moving_obstacle_steps_away_from_it():
    """The bound never covers the robot's own free cell, else every step would look unsafe."""
    position, target = torch.tensor([[1.05, 1.05]]), torch.tensor([[3.05, 1.05]])
    before, after = torch.zeros(1, 40, 40), torch.zeros(1, 40, 40)
    before[0, 12, 10] = 1.0
    after[0, 11, 10] = 1.0  # it came one cell closer, from the north
    shield = SafetyShield(StraightLine())
    shield.reset(1)
    shield.act(before, position, target)
    heading = shield.act(after, position, target).item()
    assert heading < 0  # east would end next to it; it turns south-east, away from the obstacle


def test_robots_off_the_map_are_looked_at_from_the_nearest_cell():
    """A rollout keeps stepping finished episodes; one that left the map must not break the batch."""
    shield = SafetyShield(StraightLine())
    shield.reset(2)
    grid = torch.zeros(2, 40, 40)
    position, target = torch.tensor([[-0.3, 4.2], [2.0, 2.0]]), torch.tensor([[1.0, 1.0], [3.0, 3.0]])
    for column in (5, 6, 7):  # an obstacle moving east, far from both robots
        grid = torch.zeros(2, 40, 40)
        grid[:, 30, column] = 1.0
        heading = shield.act(grid, position, target)
    assert torch.isfinite(heading).all()
    assert heading[1].item() == pytest.approx(torch.pi / 4)  # the robot on the map keeps its safe heading


def test_latency_on_moving_maps_meets_changing_grids():
    shield = SafetyShield(StraightLine())
    timing = latency(shield, NavConfig(moving=True), calls=8, batch=8)
    assert timing["one_robot_p99_ms"] > 0
    assert shield.history.moving.all()  # the grids it was timed on moved: the moving path was timed


def test_a_robot_given_a_new_target_starts_a_new_episode_in_the_shield_and_the_planner_it_wraps():
    config = NavConfig(moving=True)
    task = NavTask(config, seed=3)
    state = task.reset(3)
    shield = load_policy("shield:predictive_tracked")[1]
    shield.reset(3)
    histories = (shield.history, shield.policy.history)
    for _ in range(4):
        shield.act(state.grid, state.position, state.target)
        state, _ = task.step(state, torch.zeros(3))
    assert [h.seen.tolist() for h in histories] == [[4, 4, 4]] * 2
    target = state.target.clone()
    target[1] = target[1].flip(0)  # robot 1's new episode (a target of its own map, as a user would hand it)
    shield.act(state.grid, state.position, target)
    assert [h.seen.tolist() for h in histories] == [[5, 1, 5]] * 2  # the others go on
    shield.act(state.grid, state.position, target)  # the same targets: nobody restarts
    assert [h.seen.tolist() for h in histories] == [[6, 2, 6]] * 2
    shield.act(state.grid, state.position, target.flip(1))  # every robot's: all start afresh, as after a reset
    assert [h.seen.tolist() for h in histories] == [[1, 1, 1]] * 2 and all(len(h.frames) == 1 for h in histories)
