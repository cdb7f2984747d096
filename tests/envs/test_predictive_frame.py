"""``obs.predictive`` and ``env.action=predictive_frame``: the predictive planner's heading as an
observation and as the action's frame, per robot through steps and partial resets."""

from __future__ import annotations

import pytest
import torch
from torchrl.envs.utils import check_env_specs

from aenav.encoders.config import ObsConfig
from aenav.envs.config import EnvConfig
from aenav.envs.factory import make_env
from aenav.planners import PredictivePlanner
from aenav.task import NavConfig

PREDICTIVE = ObsConfig(kind="local", patch_size=11, pose="relative", history=2, predictive=True)
BOUNDS = ObsConfig(kind="local", patch_size=11, pose="relative", history=2, predictive=True, bounds=True)


def predictive_env(nav: NavConfig | None = None, obs: ObsConfig = PREDICTIVE, **kwargs):
    return make_env(nav or NavConfig(moving=True), obs, None, batch_size=6, seed=2,
                    action="predictive_frame", **kwargs)  # fmt: skip


@pytest.mark.parametrize("obs, width", [(PREDICTIVE, 8 + 2 + 2 * 121), (BOUNDS, 8 + 2 + 2 * 121 + 3 * 121)],
                         ids=["heading", "bounds"])  # fmt: skip
@pytest.mark.parametrize("moving", [False, True], ids=["static", "moving"])
def test_specs_hold(moving, obs, width):
    env = predictive_env(NavConfig(moving=moving), obs, for_agent=True)
    check_env_specs(env)
    assert env.observation_spec["observation"].shape[-1] == width


def test_action_one_zero_is_the_predictive_planner_through_partial_resets():
    """(1, 0) in the predictive frame moves every robot as the planner itself would, also after an
    episode restarts beside others that go on (its memory restarts for that robot alone); the
    bounds it shows (``obs.bounds``) are those that planner searched against, around the robot."""
    env = predictive_env(obs=BOUNDS)
    td = env.reset()
    planners: dict[int, PredictivePlanner] = {}
    episode = torch.zeros(6, dtype=torch.long)  # which episode each row is in
    restarts = 0
    for _ in range(60):
        expected, searched = torch.empty(6), torch.empty(6, 3 * 121)
        for row in range(6):  # each episode alone, with a planner of its own
            planner = planners.setdefault(row * 1000 + int(episode[row]), PredictivePlanner())
            position = td["position"][row : row + 1]
            expected[row] = planner.act(td["grid"][row : row + 1], position, td["target"][row : row + 1])[0]
            searched[row] = planner.searched_windows(position).flatten()
        assert torch.allclose(td["predictive_code"], torch.stack((expected.cos(), expected.sin()), -1), atol=1e-5)
        assert torch.equal(td["bound_cells"], searched)
        td["action"] = torch.tensor([[1.0, 0.0]]).expand(6, 2)
        out, td = env.step_and_maybe_reset(td)
        moved = out["position"] + 0.1 * torch.stack((expected.cos(), expected.sin()), -1)
        going = ~out["next", "out_of_map"][:, 0]
        assert torch.allclose(out["next", "position"][going], moved[going], atol=1e-5)
        done = out["next", "done"][:, 0]
        episode += done.long()
        restarts += int(done.sum())
    assert restarts > 0  # the partial resets were exercised


def test_bad_settings_are_named():
    from aenav.config import TrainConfig

    with pytest.raises(ValueError, match=r"obs\.predictive=true needs obs=local"):
        ObsConfig(kind="paper", predictive=True)
    with pytest.raises(ValueError, match=r"obs\.bounds=true.*needs obs\.predictive=true"):
        ObsConfig(kind="local", bounds=True)
    with pytest.raises(ValueError, match=r"obs\.predictive_risk.*needs obs\.predictive=true"):
        ObsConfig(kind="local", predictive_risk=0.25)
    for bad in (-0.5, float("inf"), True):
        with pytest.raises(ValueError, match=r"obs\.predictive_risk must be a finite number"):
            ObsConfig(kind="local", predictive=True, predictive_risk=bad)
    with pytest.raises(ValueError, match=r"obs\.predictive_depth.*needs obs\.predictive=true"):
        ObsConfig(kind="local", predictive_depth=8)
    for bad in (2, 8.0, True):
        with pytest.raises(ValueError, match=r"obs\.predictive_depth must be an integer ≥ 3"):
            ObsConfig(kind="local", predictive=True, predictive_depth=bad)
    local = ObsConfig(kind="local", patch_size=11, pose="relative")
    with pytest.raises(ValueError, match=r"env\.action=predictive_frame.*obs\.predictive=true"):
        TrainConfig(env=EnvConfig(action="predictive_frame"), obs=local)
    with pytest.raises(ValueError, match=r"env\.action=predictive_frame.*obs\.predictive=true"):
        make_env(NavConfig(), local, None, batch_size=2, action="predictive_frame")


def test_a_checkpoints_memory_makes_a_new_env_plan_as_the_old_one():
    """A training checkpoint keeps the planner's grids (``transform_memories``): an env restored
    from it, episodes and memory, goes on with the same predictive headings."""
    from aenav.encoders.transforms import load_transform_memories, transform_memories

    env = predictive_env(for_agent=True)
    td = env.reset()
    one_zero = torch.tensor([[1.0, 0.0]]).expand(6, 2)
    for _ in range(5):
        _, td = env.step_and_maybe_reset(td.set("action", one_zero))
    snapshot, memories = env.base_env.snapshot(), transform_memories(env.transform)
    assert len(memories) == 1 and len(next(iter(memories.values()))["frames"]) == 3
    other = predictive_env(for_agent=True)
    other.reset()
    other.base_env.restore(snapshot)
    load_transform_memories(other.transform, memories, "cpu")
    carried = td.clone()
    for _ in range(5):
        out, td = env.step_and_maybe_reset(td.set("action", one_zero))
        out_other, carried = other.step_and_maybe_reset(carried.set("action", one_zero))
        assert torch.equal(out["next", "predictive_code"], out_other["next", "predictive_code"])


def test_the_frame_is_the_risk_aware_tracked_planner_with_obs_predictive_risk_and_depth(tmp_path):
    """``obs.predictive_risk`` weighs the search of the planner whose heading is the frame and
    ``obs.predictive_depth`` sets its memory, in the env and in ``aenav.Policy`` loaded from ``agent.pt``
    (older files, without the keys, plan at 0 with three grids)."""
    from aenav.agents import AgentConfig, build_agent
    from aenav.encoders.config import AEConfig
    from aenav.encoders.transforms import PredictiveDirection
    from aenav.policy import Policy, save_policy

    obs = ObsConfig(kind="local", patch_size=11, pose="relative", history=2, predictive=True, predictive_risk=0.25,
                    predictive_depth=8)  # fmt: skip
    env = predictive_env(obs=obs)
    direction = next(t for t in env.transform if isinstance(t, PredictiveDirection))
    assert direction.planner.risk == 0.25 and direction.planner.history.depth == 8
    agent_cfg = AgentConfig(name="td3")
    agent = build_agent(agent_cfg, predictive_env(obs=obs, for_agent=True))
    path = save_policy(tmp_path / "agent.pt", agent.actor, env=EnvConfig(action="predictive_frame"), obs=obs,
                       ae=AEConfig(), agent=agent_cfg, checkpoint=None, summary={})  # fmt: skip
    loaded = Policy.load(path).predictive.planner
    assert loaded.risk == 0.25 and loaded.history.depth == 8
    older = torch.load(path, weights_only=False)
    del older["obs"]["predictive_risk"], older["obs"]["predictive_depth"]
    torch.save(older, tmp_path / "older.pt")
    planner = Policy.load(tmp_path / "older.pt").predictive.planner
    assert planner.risk == 0.0 and planner.history.depth == 3
