"""NavEnv: specs, partial resets, seeding."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict
from torchrl.envs.utils import check_env_specs

from aenav.envs import NavEnv


@pytest.mark.parametrize("moving", [False, True])
@pytest.mark.parametrize("batch", [1, 64])
def test_check_env_specs(moving, batch):
    check_env_specs(NavEnv(batch_size=batch, moving=moving, seed=0))


@pytest.mark.parametrize("grid_size", [10, 20])
def test_other_grid_sizes(grid_size):
    env = NavEnv(batch_size=8, grid_size=grid_size, seed=0)
    check_env_specs(env)
    assert env.reset()["grid"].shape == (8, grid_size, grid_size)


def test_specs_have_batch_dims():
    env = NavEnv(batch_size=5, seed=0)
    assert env.observation_spec["grid"].shape == (5, 40, 40)
    for key in ("position", "target"):
        assert env.observation_spec[key].shape == (5, 2)
    for key in ("success", "collision", "out_of_map"):
        assert env.observation_spec[key].shape == (5, 1)
    for key in ("done", "terminated", "truncated"):
        assert env.full_done_spec[key].shape == (5, 1)
    assert env.reward_spec.shape == (5, 1) and env.action_spec.shape == (5, 1)


def test_partial_reset_leaves_other_rows_untouched():
    env = NavEnv(batch_size=6, seed=0)
    td = env.reset()
    td["action"] = torch.zeros(6, 1)
    td = env.step(td)["next"]
    before = {k: td[k].clone() for k in ("grid", "position", "target")}
    steps_before = env.state.steps.clone()
    mask = torch.tensor([True, False, False, True, False, False])[:, None]
    td["_reset"] = mask
    out = env.reset(td)
    keep = ~mask[:, 0]
    for key, value in before.items():
        assert torch.equal(out[key][keep], value[keep])
        assert not torch.equal(out[key][~keep], value[~keep]) or key == "grid"
    assert torch.equal(env.state.steps[keep], steps_before[keep])
    assert (env.state.steps[~keep] == 0).all()
    assert torch.equal(env.state.position, out["position"])


def rollout(env, seed, steps=60):
    env.set_seed(seed)
    gen = torch.Generator().manual_seed(123)
    actions = (torch.rand(steps, env.batch_size[0], 1, generator=gen) * 2 - 1) * torch.pi
    td = env.reset()
    out = []
    for t in range(steps):
        td["action"] = actions[t]
        td, next_td = env.step_and_maybe_reset(td)
        out.append(td.clone())
        td = next_td
    return torch.stack(out)


@pytest.mark.parametrize("moving", [False, True])
def test_same_seed_same_trajectories(moving):
    a = rollout(NavEnv(batch_size=16, moving=moving), seed=5)
    b = rollout(NavEnv(batch_size=16, moving=moving), seed=5)
    c = rollout(NavEnv(batch_size=16, moving=moving), seed=6)
    assert (a == b).all()
    assert not torch.equal(a["position"], c["position"])
    assert a["next", "done"].any()  # the comparison covered auto-resets


def test_events_are_exclusive_and_match_done():
    td = rollout(NavEnv(batch_size=32, moving=True, max_steps=30), seed=1, steps=80)["next"]
    events = torch.cat([td[k] for k in ("success", "collision", "out_of_map", "truncated")], -1)
    assert (events.sum(-1) <= 1).all()
    assert torch.equal(events.any(-1), td["done"][..., 0])
    assert torch.equal(td["terminated"][..., 0], events[..., :3].any(-1))


def test_reset_then_step_state_matches_output():
    env = NavEnv(batch_size=4, seed=0)
    td = env.reset()
    assert isinstance(td, TensorDict) and not td["done"].any()
    td["action"] = torch.full((4, 1), 0.5)
    out = env.step(td)["next"]
    assert torch.equal(out["position"], env.state.position)


def test_state_before_reset_raises():
    with pytest.raises(RuntimeError, match="reset"):
        NavEnv().state  # noqa: B018
