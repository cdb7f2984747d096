"""``obs.field=true`` (``GoalField``): the goal's octile distance field around the robot, over the
cells occupied in every grid of the episode so far; carried by the env through steps and partial
resets, and the same as a cold computation at every step."""

from __future__ import annotations

import pytest
import torch
from torchrl.envs.utils import check_env_specs

from aenav.encoders.config import ObsConfig
from aenav.encoders.transforms import GoalField
from aenav.envs.factory import make_env
from aenav.task import NavConfig
from aenav.task.octile import cell_of, distance_field, successors

FIELD = ObsConfig(kind="local", patch_size=11, pose="relative", field=True)


@pytest.mark.parametrize("map_kind, moving", [("scatter", False), ("mixed", False), ("mixed", True)])
def test_specs_hold_and_the_field_comes_first_after_the_pose(map_kind, moving):
    env = make_env(NavConfig(map_kind=map_kind, moving=moving), FIELD, None, batch_size=4, seed=0, for_agent=True,
                   action="vector", reward="progress")  # fmt: skip
    check_env_specs(env)
    td = env.reset()
    assert td["observation"].shape[-1] == 8 + 2 * 121
    assert torch.equal(td["observation"][:, 8 : 8 + 121], GoalField(11, 0.1).code(td["goal_field"], td["position"]))


def test_the_code_points_down_the_field():
    """On an empty map with the goal due east, the cell east of the robot is one cell closer."""
    grid = torch.zeros(1, 40, 40)
    position, target = torch.tensor([[0.55, 2.05]]), torch.tensor([[3.55, 2.05]])
    field_t = GoalField(11, 0.1)
    field = field_t.start(grid, target)[1]
    code = field_t.code(field, position).view(11, 11)
    assert code[5, 5] == 0 and code[5, 6] == pytest.approx(-0.2) and code[5, 4] == pytest.approx(0.2)
    assert (code[:, 0] == 1).all()  # beyond the west border
    walled = grid.clone()
    walled[0, :, 10:30] = 1.0  # the goal cut off: no routing to give
    field = field_t.start(walled, target)[1]
    assert (field_t.code(field, position) == 0).all()


@pytest.mark.parametrize("moving", [False, True])
def test_the_carried_field_is_the_cold_one_through_steps_and_partial_resets(moving):
    nav = NavConfig(map_kind="mixed", moving=moving, v_max=1.0)
    env = make_env(nav, FIELD, None, batch_size=8, seed=1, action="vector")
    td = env.reset()
    resets = 0
    for _ in range(40):
        td["action"] = torch.randn(8, 2)
        out, td = env.step_and_maybe_reset(td)
        resets += int(out["next", "done"].sum())
        static, field = td["static_grid"], td["goal_field"]
        assert (static <= td["grid"]).all()  # a static cell is occupied now (and was at every step)
        cold = distance_field(static, cell_of(td["target"], nav.cell_size, nav.grid_size))
        assert torch.equal(field, cold)
        current = td["goal_moves_current"]  # the route's kept moves, where current, are the cold field's
        assert torch.equal(td["goal_moves"][current], successors(cold, static)[current])
    assert resets > 0  # partial resets happened


def test_field_needs_the_local_view():
    with pytest.raises(ValueError, match=r"obs\.field=true needs obs=local"):
        ObsConfig(kind="raw", field=True)


ROUTE = ObsConfig(kind="local", patch_size=11, pose="relative", field=True, route=True)


@pytest.mark.parametrize("moving", [False, True])
def test_route_code_is_the_direction_of_astars_waypoint_after_the_field(moving):
    from aenav.encoders.transforms import observation_layout
    from aenav.planners.astar import AStarPlanner
    from aenav.task.route import ROUTE_CLEARANCE

    nav = NavConfig(map_kind="rooms", moving=moving)
    env = make_env(nav, ROUTE, None, batch_size=6, seed=2, for_agent=True, action="route_frame", reward="progress")
    check_env_specs(env)
    td = env.reset()
    assert td["observation"].shape[-1] == 8 + 121 + 2 + 121
    layout = observation_layout("local", code_size=121, patch_size=11, pose="relative", field=True, route=True)
    assert layout.floats == 131
    for _ in range(3):
        heading = AStarPlanner(clearance=ROUTE_CLEARANCE).act(td["static_grid"], td["position"], td["target"])
        code = td["observation"][:, 8 + 121 : 8 + 123]
        assert torch.allclose(code, torch.stack((heading.cos(), heading.sin()), -1), atol=1e-6)
        td["action"] = torch.tensor([[1.0, 0.0]]).expand(6, 2)
        td = env.step(td)["next"]
        if td["done"].any():
            break


def test_route_needs_the_field():
    with pytest.raises(ValueError, match=r"obs\.route=true .* needs obs\.field=true"):
        ObsConfig(kind="local", route=True)
