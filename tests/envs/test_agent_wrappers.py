"""The agent-side env wrappers: the vector action, the progress reward, the local view."""

from __future__ import annotations

import math

import pytest
import torch
from torchrl.envs.utils import check_env_specs

from aenav.encoders.config import ObsConfig
from aenav.envs.action import vector_to_heading
from aenav.envs.config import EnvConfig
from aenav.envs.factory import make_env
from aenav.task import NavConfig
from aenav.task.window import egocentric_patch

LOCAL = ObsConfig(kind="local", patch_size=11, pose="relative")


def local_env(nav=None, obs=LOCAL, **kwargs):
    return make_env(nav or NavConfig(), obs, None, batch_size=8, seed=0, **kwargs)


@pytest.mark.parametrize("moving, history", [(False, 1), (True, 2)])
def test_specs_hold_for_the_local_view_with_vector_actions(moving, history):
    obs = ObsConfig(kind="local", patch_size=11, pose="relative", history=history)
    env = local_env(NavConfig(moving=moving), obs, for_agent=True, action="vector", reward="progress")
    check_env_specs(env)
    assert env.observation_spec["observation"].shape[-1] == 8 + history * 121
    assert env.full_action_spec["action"].shape[-1] == 2


def test_vector_action_moves_the_robot_along_its_direction():
    env = local_env(action="vector")
    td = env.reset()
    vector = torch.randn(8, 2)
    td["action"] = vector
    out = env.step(td)
    heading = torch.atan2(vector[:, 1], vector[:, 0])
    expected = td["position"] + 0.1 * torch.stack((heading.cos(), heading.sin()), -1)
    assert torch.allclose(out["next", "position"], expected, atol=1e-5)
    assert torch.equal(out["action"], vector)  # the agent's own action is what a buffer stores
    assert torch.allclose(vector_to_heading(torch.tensor([[-1.0, -1e-7]])), torch.tensor([[-math.pi]]), atol=1e-6)


@pytest.mark.parametrize("step_cost, failure", [(0.0, None), (0.1, None), (0.0, 30.0)])
def test_progress_reward_is_distance_gained_per_step_plus_terminal_bonus(step_cost, failure):
    env = local_env(for_agent=True, action="vector", reward="progress", reward_terminal=10.0, step_cost=step_cost,
                    reward_failure=failure)  # fmt: skip
    data = env.rollout(30, break_when_any_done=False)
    target = data["target"]
    before = (data["position"] - target).norm(dim=-1)
    after = (data["next", "position"] - target).norm(dim=-1)
    nxt = data["next"]
    failed = (nxt["collision"] | nxt["out_of_map"]).float()[..., 0]
    assert failed.any()  # the failure penalty was exercised
    terminal = 10.0 * nxt["success"].float()[..., 0] - (10.0 if failure is None else failure) * failed
    assert torch.allclose(nxt["reward"][..., 0], (before - after) / 0.1 - step_cost + terminal, atol=1e-4)


def test_local_view_is_the_egocentric_patch_and_the_relative_goal():
    env = local_env()
    td = env.reset()
    obs = td["observation"]
    patch = egocentric_patch(td["grid"], td["position"], 11, 0.1).flatten(1)
    assert torch.equal(obs[:, 8:], patch)
    delta = td["target"] - td["position"]
    distance = delta.norm(dim=-1)
    assert torch.allclose(obs[:, :2], delta / 4.0) and torch.allclose(obs[:, 2], distance / 4.0)
    assert torch.allclose(obs[:, 3], (distance / 0.1).clamp(max=10) / 10)
    assert torch.allclose(obs[:, 4:6].norm(dim=-1), torch.ones(8))
    assert (obs[:, 6:8].abs() <= 0.5).all()


def test_history_shows_the_previous_grid_from_the_current_cell():
    obs = ObsConfig(kind="local", patch_size=11, pose="relative", history=2)
    env = local_env(NavConfig(moving=True, v_max=1.0), obs, for_agent=True, action="vector")
    td = env.reset()
    assert torch.equal(td["observation"][:, 8:129], td["observation"][:, 129:])  # at reset: no motion yet
    grid_before = td["grid"].clone()
    td["action"] = torch.zeros(8, 2) + torch.tensor([1.0, 0.0])
    nxt = env.step(td)["next"]
    prev = egocentric_patch(grid_before, nxt["position"], 11, 0.1).flatten(1)
    assert torch.equal(nxt["observation"][:, 129:], prev)


@pytest.mark.parametrize("key, value", [("action", "angle"), ("reward", "sparse")])
def test_unknown_action_or_reward_is_named(key, value):
    with pytest.raises(ValueError, match=value):
        local_env(**{key: value})


@pytest.mark.parametrize(
    "kwargs, match",
    [({"pose": "polar"}, "obs.pose"), ({"history": 3, "kind": "local"}, "obs.history"),
     ({"history": 2, "kind": "paper"}, "obs.history"), ({"visits": True, "kind": "raw"}, "obs.visits"),
     ({"kind": "local", "patch_size": 10}, "obs.patch_size"), ({"kind": "none"}, "obs.kind")],
)  # fmt: skip
def test_bad_local_view_settings_are_named(kwargs, match):
    with pytest.raises(ValueError, match=match):
        ObsConfig(**kwargs)


def test_visit_counts_follow_each_episode_through_partial_resets():
    obs = ObsConfig(kind="local", patch_size=5, pose="relative", visits=True)
    env = local_env(obs=obs, for_agent=True, action="vector")
    td = env.reset()
    assert torch.equal(td["visits"].sum((1, 2)), torch.ones(8))
    expected = td["visits"].clone()
    for _ in range(40):
        td["action"] = torch.randn(8, 2)
        out, td = env.step_and_maybe_reset(td)
        nxt = out["next"]
        cell = torch.floor(nxt["position"] / 0.1).long().clamp(0, 39)
        expected[torch.arange(8), cell[:, 1], cell[:, 0]] += 1
        assert torch.equal(nxt["visits"], expected)
        done = nxt["done"][:, 0]
        start = torch.floor(td["position"] / 0.1).long()
        fresh = torch.zeros_like(expected)
        fresh[torch.arange(8), start[:, 1], start[:, 0]] = 1
        expected = torch.where(done[:, None, None], fresh, expected)
        assert torch.equal(td["visits"], expected)
    assert td["observation"].shape[-1] == 8 + 2 * 25
    centre = td["observation"][:, 8 + 25 + 12]  # the robot's own cell in the visit patch
    assert (centre > 0).all()


def test_goal_frame_action_one_zero_heads_straight_for_the_target():
    env = local_env(action="goal_frame")
    td = env.reset()
    td["action"] = torch.tensor([[1.0, 0.0]]).expand(8, 2)
    out = env.step(td)
    delta = td["target"] - td["position"]
    expected = td["position"] + 0.1 * delta / delta.norm(dim=-1, keepdim=True)
    assert torch.allclose(out["next", "position"], expected, atol=1e-5)
    td = env.reset()
    td["action"] = torch.tensor([[0.0, 1.0]]).expand(8, 2)  # a quarter turn left of the goal
    step = env.step(td)["next", "position"] - td["position"]
    delta = td["target"] - td["position"]
    assert torch.allclose((step * delta).sum(-1), torch.zeros(8), atol=1e-5)
    assert (step[:, 0] * delta[:, 1] - step[:, 1] * delta[:, 0] < 0).all()


ROUTED = ObsConfig(kind="local", patch_size=11, pose="relative", field=True)


@pytest.mark.parametrize("map_kind", ["rooms", "mazes"])
def test_route_frame_action_one_zero_follows_replanning_astar(map_kind):
    """(1, 0) in the route's frame is A*'s heading (with the route's clearance): the same waypoint, read
    from the same field."""
    from aenav.planners.astar import AStarPlanner
    from aenav.task.route import ROUTE_CLEARANCE

    env = local_env(NavConfig(map_kind=map_kind), ROUTED, action="route_frame")
    astar = AStarPlanner(clearance=ROUTE_CLEARANCE)
    td = env.reset()
    for _ in range(6):
        heading = astar.act(td["grid"], td["position"], td["target"])
        td["action"] = torch.tensor([[1.0, 0.0]]).expand(8, 2)
        out = env.step(td)["next"]
        moved = td["position"] + 0.1 * torch.stack((heading.cos(), heading.sin()), -1)
        assert torch.allclose(out["position"], moved, atol=1e-5)
        assert not out["done"].any()  # A* neither collides nor leaves the map in six steps
        td = out


def test_route_frame_turns_relative_to_the_route():
    from aenav.envs.action import HeadingFromVector

    env = local_env(NavConfig(map_kind="rooms"), ROUTED, action="route_frame")
    to_heading = next(t for t in env.transform if isinstance(t, HeadingFromVector))
    td = env.reset()
    straight = to_heading.heading(torch.tensor([[1.0, 0.0]]).expand(8, 2), td)
    left = to_heading.heading(torch.tensor([[0.0, 1.0]]).expand(8, 2), td)  # a quarter turn left of the route
    assert torch.allclose(torch.remainder(left - straight, 2 * math.pi), torch.full((8, 1), math.pi / 2), atol=1e-5)


def test_route_frame_needs_the_goal_field():
    from aenav.config import TrainConfig
    from aenav.envs.action import HeadingFromVector
    from aenav.envs.config import EnvConfig

    with pytest.raises(ValueError, match=r"route_frame.*obs\.field=true"):
        local_env(action="route_frame")
    with pytest.raises(ValueError, match=r"env\.action=route_frame.*obs\.field=true"):
        TrainConfig(env=EnvConfig(action="route_frame"), obs=LOCAL)
    with pytest.raises(ValueError, match=r"frame must be one of .*'sideways'"):
        HeadingFromVector("sideways")
    with pytest.raises(KeyError, match=r"goal_field"):
        td = local_env().reset()
        HeadingFromVector("route_frame", cell_size=0.1).heading(torch.zeros(8, 2), td)


def test_route_distance_goes_round_walls_and_is_continuous():
    from aenav.task.octile import cell_of, distance_field
    from aenav.task.route import route_distance

    grid = torch.zeros(1, 40, 40)
    grid[0, 10:30, 20] = 1  # a wall x ∈ [2.0, 2.1], y ∈ [1, 3]
    target = torch.tensor([[3.0, 2.0]])
    field = distance_field(grid, cell_of(target, 0.1, 40))
    here = torch.tensor([[1.0, 2.0]])
    assert float(route_distance(field, here, target, 0.1)) > 2.5  # round the wall, not the 2 m through it
    # Across a cell border, the estimate moves with the position (no jump of a cell's size).
    a, b = torch.tensor([[1.0499, 2.0]]), torch.tensor([[1.0501, 2.0]])
    assert abs(float(route_distance(field, a, target, 0.1) - route_distance(field, b, target, 0.1))) < 1e-3
    assert torch.allclose(route_distance(field, target, target, 0.1), torch.zeros(1))
    outside = torch.tensor([[-0.5, 2.0]])  # left the map: the straight line
    assert torch.allclose(route_distance(field, outside, target, 0.1), (outside - target).norm(dim=-1))


def test_route_progress_reward_credits_the_detour():
    env = local_env(NavConfig(map_kind="rooms"), ROUTED, action="route_frame", reward="route_progress")
    straight = local_env(NavConfig(map_kind="rooms"), ROUTED, action="route_frame", reward="progress")
    rewards, euclidean = [], []
    for e, out in ((env, rewards), (straight, euclidean)):
        td = e.reset()
        for _ in range(10):
            td["action"] = torch.tensor([[1.0, 0.0]]).expand(8, 2)  # A*'s heading: along the route
            step = e.step(td)["next"]
            out.append(step["reward"][~step["done"]])
            td = step
    rewards, euclidean = torch.cat(rewards), torch.cat(euclidean)
    # Along the route every step is progress along it (up to octile's slack); not so in a straight line.
    assert (rewards > 0.3).all() and rewards.mean() > 0.85
    assert euclidean.min() < rewards.min()
    with pytest.raises(ValueError, match=r"route_progress.*obs\.field=true"):
        local_env(action="vector", reward="route_progress")


def test_a_failure_penalty_needs_a_progress_reward_and_is_named():
    with pytest.raises(ValueError, match=r"env\.reward_failure must be ≥ 0.*env\.reward=task"):
        EnvConfig(reward_failure=30.0)
    with pytest.raises(ValueError, match=r"env\.reward_failure must be ≥ 0.*got -1\.0"):
        EnvConfig(reward="progress", reward_failure=-1.0)
    assert EnvConfig(reward="progress", reward_failure=30.0).learning()["reward_failure"] == 30.0
