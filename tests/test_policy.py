"""``aenav.Policy``: a trained actor called from outside, in the task's conventions."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import torch

import aenav
from aenav.agents import AgentConfig, build_agent
from aenav.encoders.checkpoint import AECheckpoint
from aenav.encoders.config import AEConfig, ObsConfig
from aenav.encoders.training import build_model
from aenav.envs.action import vector_to_heading
from aenav.envs.config import EnvConfig
from aenav.envs.factory import make_env
from aenav.policy import save_policy
from aenav.task import NavConfig


def saved_policy(tmp_path, obs: ObsConfig, nav: NavConfig, agent_cfg: AgentConfig | None = None,
                 ae: AEConfig | None = None):  # fmt: skip
    """``ae`` defaults to the autoencoder ``obs`` reads (its kind and patch; ``paper`` for the raw kinds)."""
    torch.manual_seed(0)
    ae = ae or AEConfig(kind=obs.kind if obs.encoded else "paper", grid_size=nav.grid_size, patch_size=obs.patch_size)
    checkpoint = AECheckpoint(build_model(ae), ae.identity()) if obs.encoded else None
    agent_cfg = agent_cfg or AgentConfig(actor_hidden=[32, 16])
    env = make_env(nav, obs, checkpoint, batch_size=6, seed=3, action=getattr(nav, "action", "heading"))
    agent = build_agent(agent_cfg, env)
    path = save_policy(tmp_path / "agent.pt", agent.actor, env=nav, obs=obs, ae=ae, agent=agent_cfg,
                       checkpoint=checkpoint, summary={})  # fmt: skip
    return path, env, agent


TD3 = AgentConfig(name="td3", actor_hidden=[32, 16], critic_hidden=[16])


@pytest.mark.parametrize(
    "obs, ae, nav, agent_cfg",
    [(ObsConfig(), None, NavConfig(), None), (ObsConfig(kind="raw"), None, NavConfig(grid_size=10), None),
     (ObsConfig(kind="ego", patch_size=7), AEConfig(kind="ego", patch_size=7, hidden=[16], code_size=8), NavConfig(),
      None),
     (ObsConfig(kind="local", patch_size=11, pose="relative"), None, EnvConfig(action="vector"), TD3),
     (ObsConfig(kind="local", patch_size=11, pose="relative"), None, EnvConfig(action="goal_frame"), TD3)],
    ids=["paper", "raw", "ego", "local-td3-vector", "local-td3-goal-frame"],
)  # fmt: skip
def test_policy_matches_the_training_pipeline(tmp_path, obs, ae, nav, agent_cfg):
    path, env, agent = saved_policy(tmp_path, obs, nav, agent_cfg, ae)
    policy = aenav.Policy.load(path)
    assert (policy.grid_size, policy.map_size, policy.step_size) == (nav.grid_size, 4.0, 0.1)
    state = env.base_env.task.reset(6)
    policy.reset(6)
    heading = policy.act(state.grid, state.position, state.target)
    td = env.transform(env.base_env._output(state, {}).clone())
    with torch.no_grad():
        action = agent.actor(td)["action"]
    frame = (td["position"], td["target"]) if getattr(nav, "action", None) == "goal_frame" else (None, None)
    expected = vector_to_heading(action, *frame)[:, 0] if action.shape[-1] == 2 else action[:, 0]
    assert heading.shape == (6,) and torch.allclose(heading, expected, atol=1e-6)
    assert not heading.requires_grad


@pytest.mark.parametrize(
    "obs, nav",
    [(ObsConfig(kind="local", patch_size=11, pose="relative", history=2), EnvConfig(moving=True, action="goal_frame")),
     (ObsConfig(kind="local", patch_size=11, pose="relative", visits=True), EnvConfig(action="goal_frame")),
     (ObsConfig(kind="local", patch_size=11, pose="relative", history=2, field=True),
      EnvConfig(moving=True, map_kind="mixed", action="goal_frame"))],
    ids=["history", "visits", "field"],
)  # fmt: skip
def test_policy_with_memory_sees_what_the_env_showed_in_training(tmp_path, obs, nav):
    path, env, agent = saved_policy(tmp_path, obs, nav, TD3)
    env = make_env(nav, obs, None, batch_size=6, seed=3, action="goal_frame")
    policy = aenav.Policy.load(path)
    policy.reset(6)
    td = env.reset()
    for _ in range(4):
        with torch.no_grad():
            expected = vector_to_heading(agent.actor(td.clone())["action"], td["position"], td["target"])[:, 0]
        heading = policy.act(td["grid"], td["position"], td["target"])
        assert torch.allclose(heading, expected, atol=1e-6)
        goal = td["target"] - td["position"]
        relative = heading - torch.atan2(goal[:, 1], goal[:, 0])
        td["action"] = torch.stack((relative.cos(), relative.sin()), -1)
        td = env.step(td)["next"]
        td = td.exclude("reward", "done", "terminated", "truncated", "success", "collision", "out_of_map")


ROUTE = ObsConfig(kind="local", patch_size=11, pose="relative", visits=True, field=True, route=True)
PREDICTIVE = ObsConfig(kind="local", patch_size=11, pose="relative", history=2, predictive=True)
BOUNDS = ObsConfig(kind="local", patch_size=11, pose="relative", history=2, predictive=True, bounds=True)


@pytest.mark.parametrize(
    "obs, nav",
    [(ROUTE, EnvConfig(map_kind="rooms", action="route_frame")),
     (ROUTE, EnvConfig(moving=True, map_kind="rooms", action="route_frame")),
     (PREDICTIVE, EnvConfig(moving=True, map_kind="mixed", action="predictive_frame")),
     (BOUNDS, EnvConfig(moving=True, map_kind="mixed", action="predictive_frame"))],
    ids=["route-static", "route-moving", "predictive-moving", "predictive-bounds-moving"],
)  # fmt: skip
def test_framed_policy_heads_where_the_env_moves_the_robot(tmp_path, obs, nav):
    """The route's frame needs the distance field and the static cells, the predictive planner's
    frame its last grids: ``Policy`` keeps them from its own calls, and its heading is the one the
    env turns the same action into."""
    path, env, agent = saved_policy(tmp_path, obs, nav, TD3)
    policy = aenav.Policy.load(path)
    policy.reset(6)
    td = env.reset()
    for _ in range(4):
        heading = policy.act(td["grid"], td["position"], td["target"])
        with torch.no_grad():
            td["action"] = agent.actor(td.clone())["action"]
        out = env.step(td)["next"]
        moved = td["position"] + 0.1 * torch.stack((heading.cos(), heading.sin()), -1)
        going = ~out["done"][:, 0] & ~out["out_of_map"][:, 0]
        assert torch.allclose(out["position"][going], moved[going], atol=1e-5)
        if out["done"].any():
            break
        td = out.exclude("reward", "done", "terminated", "truncated", "success", "collision", "out_of_map")


def test_a_new_target_restarts_that_robots_memories_alone(tmp_path):
    """A robot handed a new target starts a new episode (previous grid, visits, field), as if alone;
    the others keep theirs."""
    obs = ObsConfig(kind="local", patch_size=11, pose="relative", history=2, visits=True, field=True, route=True)
    nav = EnvConfig(moving=True, map_kind="rooms", action="route_frame")
    path, env, _ = saved_policy(tmp_path, obs, nav, TD3)
    together, first, second = (aenav.Policy.load(path) for _ in range(3))
    task = env.base_env.task
    state = task.reset(2)
    together.reset(2)
    first.reset(1)
    for _ in range(3):  # both robots build memories
        heading = together.act(state.grid, state.position, state.target)
        first.act(state.grid[:1], state.position[:1], state.target[:1])
        state, _ = task.step(state, heading)
    other = task.reset(2)
    target = torch.stack((state.target[0], other.target[1]))
    position = torch.stack((state.position[0], other.position[1]))
    grid = torch.stack((state.grid[0], other.grid[1]))
    heading = together.act(grid, position, target)
    second.reset(1)
    assert torch.allclose(heading[1:], second.act(grid[1:], position[1:], target[1:]), atol=1e-6)
    assert torch.allclose(heading[:1], first.act(grid[:1], position[:1], target[:1]), atol=1e-6)


def test_bool_and_uint8_grids_are_accepted(tmp_path):
    path, env, _ = saved_policy(tmp_path, ObsConfig(), NavConfig())
    policy = aenav.Policy.load(path)
    state = env.base_env.task.reset(2)
    a = policy.act(state.grid, state.position, state.target)
    b = policy.act(state.grid.bool(), state.position, state.target)
    c = policy.act(state.grid.to(torch.uint8), state.position, state.target)
    assert torch.equal(a, b) and torch.equal(a, c)


def test_bad_inputs_raise_clear_errors(tmp_path):
    path, env, _ = saved_policy(tmp_path, ObsConfig(), NavConfig())
    policy = aenav.Policy.load(path)
    s = env.base_env.task.reset(2)
    cases = [
        ((torch.zeros(2, 20, 20), s.position, s.target), "grid must be \\[B, 40, 40\\]"),
        ((s.grid, s.position[:, :1], s.target), "position must be \\[2, 2\\]"),
        ((s.grid, s.position, torch.full((2, 2), float("nan"))), "target contains NaN"),
        ((s.grid, torch.full((2, 2), float("inf")), s.target), "position contains NaN or inf"),
        ((torch.full_like(s.grid, float("nan")), s.position, s.target), "grid contains NaN"),
        ((torch.full_like(s.grid, 2.0), s.position, s.target), "only 0"),
        ((torch.full_like(s.grid, 0.5), s.position, s.target), "only 0"),
        ((s.grid.long(), s.position, s.target), "grid must be float, bool or uint8"),
        ((s.grid.numpy(), s.position, s.target), "torch tensor"),
    ]
    for args, message in cases:
        with pytest.raises(ValueError, match=message):
            policy.act(*args)


def test_bad_files(tmp_path):
    with pytest.raises(FileNotFoundError):
        aenav.Policy.load(tmp_path / "none.pt")
    (tmp_path / "junk.pt").write_bytes(b"junk")
    with pytest.raises(ValueError, match="truncated or corrupt"):
        aenav.Policy.load(tmp_path / "junk.pt")
    torch.save({"weights": torch.zeros(2)}, tmp_path / "other.pt")
    with pytest.raises(ValueError, match="not an aenav policy"):
        aenav.Policy.load(tmp_path / "other.pt")


def test_loading_imports_neither_hydra_nor_wandb(tmp_path):
    path, _, _ = saved_policy(tmp_path, ObsConfig(), NavConfig())
    code = (
        "import sys, torch, aenav\n"
        f"p = aenav.Policy.load({str(path)!r})\n"
        "p.act(torch.zeros(1, 40, 40), torch.tensor([[1.0, 1.0]]), torch.tensor([[3.0, 3.0]]))\n"
        "print('hydra' in sys.modules, 'wandb' in sys.modules)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "False False"


@pytest.mark.parametrize("name, value", [("position", [[-0.01, 1.0]]), ("target", [[1.0, 4.5]])])
def test_act_rejects_points_outside_the_map(tmp_path, name, value):
    path, _, _ = saved_policy(tmp_path, ObsConfig(kind="raw"), NavConfig(grid_size=10))
    policy = aenav.Policy.load(path)
    points = {"position": torch.tensor([[1.0, 1.0]]), "target": torch.tensor([[3.0, 3.0]])}
    points[name] = torch.tensor(value)
    with pytest.raises(ValueError, match=f"{name} must lie in the map"):
        policy.act(torch.zeros(1, 10, 10), points["position"], points["target"])
    corners = policy.act(torch.zeros(2, 10, 10), torch.tensor([[0.0, 0.0], [4.0, 4.0]]), torch.tensor([[4.0, 0.0]] * 2))
    assert corners.shape == (2,)  # the border is inside


def test_policy_files_from_before_the_obs_group_load(tmp_path):
    """Files written while ``ae`` named the observation too (``ae.kind=local``, ``ae.visits``, no ``obs``)."""
    obs = ObsConfig(kind="local", patch_size=11, pose="relative", visits=True)
    path, env, _ = saved_policy(tmp_path, obs, EnvConfig(action="goal_frame"), TD3)
    payload = torch.load(path, weights_only=True)
    payload["ae"] = {**payload["ae"], "kind": "local", "patch_size": 11, "pose": "relative", "history": 1,
                     "visits": True}  # fmt: skip
    del payload["obs"]
    torch.save(payload, tmp_path / "old.pt")
    new, old = aenav.Policy.load(path), aenav.Policy.load(tmp_path / "old.pt")
    state = env.base_env.task.reset(6)
    new.reset(6)
    old.reset(6)
    heading = new.act(state.grid, state.position, state.target)
    assert torch.equal(heading, old.act(state.grid, state.position, state.target))


def test_the_committed_navigating_policy_loads_and_acts():
    """``sota_runs``' agent.pt files predate the ``obs`` group (their ``ae`` says ``kind: local``)."""
    path = Path(__file__).parents[1] / "sota_runs/navigation/final/static/seed0/agent.pt"
    assert "obs" not in torch.load(path, weights_only=True)  # still the old layout
    policy = aenav.Policy.load(path)
    assert policy.grid_size == 40 and policy.visit_counter is not None  # obs=local with obs.visits=true
    grid = torch.zeros(3, 40, 40)
    grid[:, 18:22, 18:22] = 1
    position = torch.tensor([[0.5, 0.5], [3.5, 0.5], [0.5, 3.5]])
    target = torch.tensor([[3.5, 3.5], [0.5, 3.5], [3.5, 0.5]])
    policy.reset(3)
    heading = policy.act(grid, position, target)
    assert heading.shape == (3,) and torch.isfinite(heading).all() and (heading.abs() <= torch.pi + 1e-6).all()


@pytest.mark.parametrize("moving", [False, True], ids=["static", "moving"])
def test_following_only_running_robots_changes_no_episode(tmp_path, moving):
    """``Policy.keep``: once some episodes end, the rollout asks only about the robots still running;
    every memory (previous grid, visits, field, the predictive planner's grids) follows them, so the
    episodes are those of a policy that sees the whole batch every step."""
    from aenav.evaluation.rollout import rollout
    from aenav.task import NavTask
    from tests.planners.test_predictive_oracle import _WholeBatch

    obs = ObsConfig(kind="local", patch_size=11, pose="relative", history=2, visits=True, field=True, route=True,
                    predictive=True)  # fmt: skip
    nav = EnvConfig(moving=moving, v_max=0.5, map_kind="mixed", action="predictive_frame")
    path, _, _ = saved_policy(tmp_path, obs, nav, TD3)
    narrow = rollout(NavTask(nav.task, seed=5), aenav.Policy.load(path), 12, record_obstacles=False)
    whole = rollout(NavTask(nav.task, seed=5), _WholeBatch(aenav.Policy.load(path)), 12, record_obstacles=False)
    assert torch.equal(narrow.outcome, whole.outcome)
    assert torch.allclose(narrow.path, whole.path, atol=1e-5)
    assert (narrow.steps < narrow.steps.max()).any()  # robots ended apart
