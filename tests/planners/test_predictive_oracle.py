"""The space-time planners: the privileged oracle's bound and hook, the predictive planner's
motion estimate, and their argument checks."""

from __future__ import annotations

import dataclasses
import math

import pytest
import torch

from aenav.evaluation.policies import load_policy
from aenav.evaluation.rollout import act_with_state, decide, rollout
from aenav.planners import BASELINES, PRIVILEGED, OraclePlanner, PredictivePlanner, StraightLine, TrackedPlanner
from aenav.shield import SafetyShield
from aenav.shield.history import GridHistory
from aenav.task import NavConfig, NavState, NavTask
from aenav.task.obstacles import rasterise


def crossing_episode(task: NavTask) -> NavState:
    """A robot heading east along y = 2 and one obstacle moving north at 1 m/s that reaches
    y = 2 when the robot reaches x = 2: the straight line meets it, mid-way."""
    cfg = task.config
    obstacles = torch.tensor([[[2.05, 1.05]]])
    velocities = torch.tensor([[[0.0, 1.0]]])
    active = torch.ones(1, 1, dtype=torch.bool)
    return NavState(
        grid=rasterise(obstacles, active, cfg.grid_size, cfg.cell_size),
        position=torch.tensor([[1.03, 2.02]]),
        target=torch.tensor([[3.03, 2.02]]),
        steps=torch.zeros(1, dtype=torch.long),
        obstacles=obstacles,
        velocities=velocities,
        active=active,
    )


def test_oracle_avoids_an_obstacle_that_crosses_the_straight_path():
    task = NavTask(NavConfig(moving=True), seed=0)
    straight = rollout(task, StraightLine(), state=crossing_episode(task))
    oracle = rollout(task, OraclePlanner(), state=crossing_episode(task))
    assert straight.rates()["collision"] == 1.0  # the episode is a real crossing
    assert oracle.rates()["success"] == 1.0


def _out_of_a_wall(task: NavTask) -> NavState:
    """A robot heading east along y = 2.05 just above a wall, and one obstacle walking north through the wall at
    1 m/s that steps out of it into the robot's cell as the robot gets there."""
    obstacles, velocities = torch.tensor([[[2.05, 1.55]]]), torch.tensor([[[0.0, 1.0]]])
    active = torch.ones(1, 1, dtype=torch.bool)
    walls = torch.zeros(1, 40, 40)
    walls[0, 15:20, 19:22] = 1.0  # rows 15-19: the obstacle is in it for its first five steps
    return NavState(grid=task.occupancy(obstacles, active, walls), position=torch.tensor([[1.55, 2.05]]),
                    target=torch.tensor([[3.05, 2.05]]), steps=torch.zeros(1, dtype=torch.long),
                    obstacles=obstacles, velocities=velocities, active=active, walls=walls)  # fmt: skip


def test_a_wall_blind_oracle_plans_as_if_the_obstacles_in_walls_were_not_there():
    task = NavTask(NavConfig(moving=True), seed=0)
    state = _out_of_a_wall(task)
    absent = dataclasses.replace(state, active=torch.zeros_like(state.active))
    blind = OraclePlanner(blind_walls=True).act_privileged(state, task.config)
    assert torch.equal(blind, OraclePlanner().act_privileged(absent, task.config))
    assert rollout(task, OraclePlanner(), state=_out_of_a_wall(task)).rates()["success"] == 1.0
    assert rollout(task, OraclePlanner(blind_walls=True), state=_out_of_a_wall(task)).rates()["collision"] == 1.0
    open_map = crossing_episode(task)  # no walls: it sees every obstacle, as the oracle does
    assert rollout(task, OraclePlanner(blind_walls=True), state=open_map).rates()["success"] == 1.0
    with pytest.raises(ValueError, match="blind_walls"):
        OraclePlanner(blind_walls="yes")


def test_oracle_never_collides_on_maps_that_do_not_move():
    task = NavTask(NavConfig(), seed=3)
    done = rollout(task, OraclePlanner(), 64)
    assert done.rates()["collision"] == 0.0 and done.rates()["out_of_map"] == 0.0
    assert done.rates()["success"] > 0.9


def test_privileged_hook_is_refused_by_ordinary_policies():
    from aenav.policy import Policy

    task = NavTask(NavConfig(moving=True), seed=1)
    state = task.reset(4)
    ordinary = [StraightLine(), PredictivePlanner(), Policy.load("sota_runs/navigation/final/static/seed0/agent.pt")]
    for policy in ordinary:
        with pytest.raises(TypeError, match="not a privileged planner"):
            act_with_state(policy, state, task.config)
        assert decide(policy, state, task.config).shape == (4,)  # they get the observation only
    with pytest.raises(TypeError, match="privileged"):
        OraclePlanner().act(state.grid, state.position, state.target)
    assert set(PRIVILEGED) == {"oracle"}
    shielded = SafetyShield(OraclePlanner())  # a shield around the oracle hands the state on, and is privileged
    assert shielded.privileged and decide(shielded, state, task.config).shape == (4,)


def test_motion_estimate_matches_the_true_velocity_signs():
    """Synthetic tracks, well apart and off the border, at 0.5–1 cell per step on each axis: after
    three grids, the sign of each obstacle's velocity along both axes is known and right."""
    cfg = NavConfig(moving=True)
    task = NavTask(cfg, seed=0)
    centres = torch.tensor([[[0.85, 0.85], [2.05, 0.95], [3.05, 2.95], [0.95, 3.05], [2.05, 2.05]]])
    velocities = torch.tensor([[[0.8, 0.6], [-0.7, 0.9], [-0.6, -0.55], [0.9, -0.75], [0.65, -0.95]]])
    active = torch.ones(1, 5, dtype=torch.bool)
    state = NavState(grid=rasterise(centres, active, cfg.grid_size, cfg.cell_size),
                     position=torch.tensor([[0.25, 2.05]]), target=torch.tensor([[3.75, 2.05]]),
                     steps=torch.zeros(1, dtype=torch.long), obstacles=centres, velocities=velocities,
                     active=active)  # fmt: skip
    planner = PredictivePlanner()
    planner.reset(1)
    for _ in range(3):
        heading = planner.act(state.grid, state.position, state.target)
        state, _ = task.step(state, heading)
    signs = planner.motion()  # from the three grids the planner saw
    # The obstacles' cells in the newest grid it saw: one step before the current state.
    seen = state.obstacles - state.velocities * cfg.dt
    cells = torch.floor(seen[0] / cfg.cell_size).long()
    for (j, i), v in zip(cells.tolist(), state.velocities[0], strict=True):
        assert signs[0, 0, i, j].item() == int(torch.sign(v[1]))  # rows: y
        assert signs[0, 1, i, j].item() == int(torch.sign(v[0]))  # columns: x


@pytest.mark.parametrize("planner", [OraclePlanner, PredictivePlanner])
@pytest.mark.parametrize("name, bad", [("horizon", 0), ("horizon", 1.5), ("branching", 1), ("beam", True)])
def test_bad_search_arguments_are_named(planner, name, bad):
    with pytest.raises(ValueError, match=name):
        planner(**{name: bad})


@pytest.mark.parametrize("bad", [-0.1, float("nan"), True, "0.5"])
def test_bad_risk_is_named(bad):
    with pytest.raises(ValueError, match="risk"):
        PredictivePlanner(risk=bad)


def test_a_search_penalty_reranks_the_nodes():
    """``penalty`` adds to the cost-to-go of each depth's nodes: a penalty that grows eastwards,
    steeper than the distance falls, turns the plan round, away from a target due east."""
    from aenav.planners.search import euclidean_cost, search_headings

    task = NavTask(NavConfig())
    position, target = torch.tensor([[1.05, 2.05]]), torch.tensor([[3.05, 2.05]])
    free = [torch.zeros(1, 40, 40)] * 3

    def east(depth, points, rows):
        return 100.0 * (points[:, 0] - position[rows, 0])

    plain, _ = search_headings(task, position, target, free, euclidean_cost(target), branching=8, beam=16)
    turned, _ = search_headings(task, position, target, free, euclidean_cost(target), branching=8, beam=16,
                                penalty=east)  # fmt: skip
    assert plain.cos() > 0.99 and turned.cos() < -0.99


def test_risk_leaves_plans_on_a_settled_grid_alone():
    """The risk ranks nodes only where the grid moves: once a grid has stayed, the plan is the one without it."""
    task = NavTask(NavConfig(), seed=3)
    state = task.reset(16)
    planners = PredictivePlanner(), PredictivePlanner(risk=1.0)
    for planner in planners:
        planner.reset(16)
        for _ in range(6):  # settle = 5 steps of the same grid
            heading = planner.act(state.grid, state.position, state.target)
        planner.final = heading
    assert torch.equal(planners[0].final, planners[1].final)


def test_risk_keeps_the_robot_away_from_where_obstacles_can_be():
    """On moving maps the risk changes plans (and the committed planner is risk = 0)."""
    task = NavTask(NavConfig(moving=True), seed=4)
    state = task.reset(64)
    headings = []
    for planner in (PredictivePlanner(), PredictivePlanner(risk=1.0)):
        planner.reset(64)
        planner.act(state.grid, state.position, state.target)
        headings.append(planner.act(state.grid, state.position, state.target))
    assert not torch.equal(*headings)


def test_bad_settle_is_named():
    with pytest.raises(ValueError, match="settle"):
        GridHistory(settle=0)


def test_planners_are_registered_with_the_policy_api():
    for name in ("predictive", "predictive_risk", "predictive_tracked", "predictive_boxed", "oracle"):
        assert BASELINES[name].name == name
        assert callable(BASELINES[name]().reset)


class _WholeBatch:
    """The same policy without ``keep``: the rollout then hands it every robot, every step."""

    def __init__(self, policy) -> None:
        self.policy = policy
        self.privileged = getattr(policy, "privileged", False)

    def reset(self, batch_size=None):
        self.policy.reset(batch_size)

    def act(self, grid, position, target):
        return self.policy.act(grid, position, target)

    def act_privileged(self, state, config):
        return self.policy.act_privileged(state, config)


@pytest.mark.parametrize("moving", [False, True])
@pytest.mark.parametrize("make", [PredictivePlanner, OraclePlanner, lambda: SafetyShield(StraightLine())])
def test_following_only_running_robots_changes_no_episode(make, moving):
    """Planners with ``keep`` are asked only about the robots still running: the episodes are the
    same as when they plan for the whole batch every step (each robot's plan is its own)."""
    config = NavConfig(moving=moving, v_max=0.5)
    narrow = rollout(NavTask(config, seed=5), make(), 16, record_obstacles=False)
    whole = rollout(NavTask(config, seed=5), _WholeBatch(make()), 16, record_obstacles=False)
    assert torch.equal(narrow.outcome, whole.outcome) and torch.equal(narrow.path, whole.path)
    assert narrow.outcome.unique().numel() >= 1 and (narrow.steps < narrow.steps.max()).any()  # robots ended apart


def test_planning_part_of_the_batch_is_what_the_whole_batch_would_do():
    """``act_rows`` (an env's partial reset) advances and plans only the robots named: the batch
    advanced in two parts decides as the batch advanced whole."""
    from aenav.envs.nav_env import NavEnv

    env = NavEnv(NavConfig(moving=True), batch_size=6, seed=1)
    td = env.reset()
    whole, parts = PredictivePlanner(), PredictivePlanner()
    first, second = torch.tensor([1, 4]), torch.tensor([0, 2, 3, 5])
    for t in range(10):
        heading = whole.act(td["grid"], td["position"], td["target"])
        if t < 2:
            split = parts.act(td["grid"], td["position"], td["target"])
        else:
            split = torch.empty(6)
            split[first] = parts.act_rows(td["grid"], td["position"], td["target"], first)
            split[second] = parts.act_rows(td["grid"], td["position"], td["target"], second)
        assert torch.allclose(heading, split, atol=1e-6)
        td = env.step(td.set("action", heading[:, None]))["next"]


def _mixed_calls(steps: int = 12) -> list[tuple[torch.Tensor, torch.Tensor, torch.Tensor]]:
    """(grid, position, target) for a batch of two: robot 0 on a map that stays (its grid settles after
    the planner's five steps), walking round a small circle so that it plans from new places, and robot 1
    on a map whose obstacles move at 1 m/s."""
    still = NavTask(NavConfig(), seed=5).reset(1)
    task = NavTask(NavConfig(moving=True, v_max=1.0), seed=4)
    moving = task.reset(1)
    calls = []
    for k in range(steps):
        walk = torch.tensor([[math.cos(k), math.sin(k)]]) * 0.07 * k
        calls.append((torch.cat([still.grid, moving.grid]), torch.cat([still.position + walk, moving.position]),
                      torch.cat([still.target, moving.target])))  # fmt: skip
        moving, _ = task.step(moving, torch.zeros(1))
    return calls


@pytest.mark.parametrize("kind", [PredictivePlanner, TrackedPlanner])
def test_static_horizon_searches_only_settled_robots_shallower(kind):
    """With ``static_horizon``, a robot whose grid has settled is planned as the planner of that horizon plans
    it, and a robot whose obstacles move, in the same batch, as the planner without it: no plan of one robot
    depends on the other's."""
    short, full, shallow = kind(static_horizon=1), kind(), kind(horizon=1)
    differs = False
    for step, (grid, position, target) in enumerate(_mixed_calls()):
        a, b, c = (p.act(grid, position, target) for p in (short, full, shallow))
        assert a[1] == b[1]
        assert a[0] == (c[0] if step >= 5 else b[0])  # settled from the sixth grid on: five seen the same
        differs |= step >= 5 and bool(b[0] != c[0])
    assert differs  # the shallower search does plan otherwise somewhere here
    assert short.static_horizon == 1 and full.static_horizon == full.horizon


@pytest.mark.parametrize("bad", [0, 1.5, True, 4])
def test_bad_static_horizon_is_named(bad):
    with pytest.raises(ValueError, match="static_horizon"):
        PredictivePlanner(static_horizon=bad)


def test_static_horizon_loads_by_spec():
    name, planner = load_policy("predictive_boxed[static_horizon=1]")
    assert name == "predictive_boxed[static_horizon=1]" and planner.static_horizon == 1 and planner.horizon == 3
