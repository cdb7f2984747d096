"""The encoder transforms on NavEnv: outputs on reset and on step, layout, specs."""

from __future__ import annotations

import pytest
import torch
from torchrl.envs.utils import check_env_specs

from aenav.encoders.checkpoint import AECheckpoint
from aenav.encoders.config import AEConfig
from aenav.encoders.training import build_model
from aenav.envs.factory import make_env
from aenav.task import NavConfig
from aenav.task.window import egocentric_patch


def checkpoint_for(ae: AEConfig) -> AECheckpoint | None:
    if ae.kind == "none":
        return None
    torch.manual_seed(0)
    return AECheckpoint(build_model(ae), ae.identity())


CASES = [
    (AEConfig(kind="paper"), 14),
    (AEConfig(kind="none"), 4 + 1600),
    (AEConfig(kind="ego", patch_size=7, hidden=[32], code_size=8), 12),
]


@pytest.mark.parametrize("moving", [False, True])
@pytest.mark.parametrize("ae, width", CASES, ids=["paper", "none", "ego"])
def test_specs_and_observation_width(ae, width, moving):
    env = make_env(NavConfig(moving=moving), ae, checkpoint_for(ae), batch_size=4, seed=0)
    check_env_specs(env)
    assert env.observation_spec["observation"].shape == (4, width)


@pytest.mark.parametrize("grid_size", [10, 20])
def test_raw_grid_baseline_at_small_sizes(grid_size):
    ae = AEConfig(kind="none", grid_size=grid_size)
    env = make_env(NavConfig(grid_size=grid_size), ae, None, batch_size=2, seed=0)
    check_env_specs(env)
    assert env.reset()["observation"].shape == (2, 4 + grid_size**2)


def test_code_on_reset_and_on_step_matches_the_encoder():
    ae = AEConfig()
    checkpoint = checkpoint_for(ae)
    env = make_env(NavConfig(moving=True), ae, checkpoint, batch_size=8, seed=0)
    td = env.reset()
    with torch.no_grad():
        expected = checkpoint.model.encode(td["grid"].flatten(1))
    assert torch.equal(td["grid_code"], expected)
    assert not td["grid_code"].requires_grad
    td["action"] = torch.zeros(8, 1)
    nxt = env.step(td)["next"]
    with torch.no_grad():
        assert torch.equal(nxt["grid_code"], checkpoint.model.encode(nxt["grid"].flatten(1)))
    assert not torch.equal(nxt["grid"], td["grid"])  # obstacles moved, the code was recomputed


def test_observation_layout_is_pose_then_code():
    ae = AEConfig()
    env = make_env(NavConfig(), ae, checkpoint_for(ae), batch_size=3, seed=1)
    td = env.reset()
    obs = td["observation"]
    assert torch.allclose(obs[:, :2], td["position"] / 2.0 - 1.0)
    assert torch.allclose(obs[:, 2:4], td["target"] / 2.0 - 1.0)
    assert torch.equal(obs[:, 4:], td["grid_code"])
    assert (obs[:, :4].abs() <= 1.0).all()


def test_ego_features_follow_the_robot():
    ae = AEConfig(kind="ego", patch_size=7, hidden=[32], code_size=8)
    checkpoint = checkpoint_for(ae)
    env = make_env(NavConfig(), ae, checkpoint, batch_size=4, seed=2)
    td = env.reset()
    patch = egocentric_patch(td["grid"], td["position"], 7, 0.1)
    assert torch.equal(td["ego_patch"], patch)
    with torch.no_grad():
        assert torch.equal(td["grid_code"], checkpoint.model.encode(patch.flatten(1)))


def test_partial_reset_recomputes_codes_of_reset_rows():
    ae = AEConfig()
    checkpoint = checkpoint_for(ae)
    env = make_env(NavConfig(), ae, checkpoint, batch_size=6, seed=3)
    rollout = env.rollout(40, break_when_any_done=False)
    with torch.no_grad():
        codes = checkpoint.model.encode(rollout["next", "grid"].flatten(-2))
    assert torch.allclose(rollout["next", "grid_code"], codes)
    assert torch.allclose(rollout["grid_code"], checkpoint.model.encode(rollout["grid"].flatten(-2)))
    assert rollout["next", "done"].any()


def test_encoder_weights_stay_frozen():
    ae = AEConfig()
    env = make_env(NavConfig(), ae, checkpoint_for(ae), batch_size=2, seed=0)
    assert all(not p.requires_grad for p in env.transform.parameters())
    env.transform.train()
    assert not env.transform[0].encoder.training


def test_wrong_checkpoint_for_env_is_refused():
    ae = AEConfig()
    with pytest.raises(ValueError, match="grid_size"):
        make_env(NavConfig(grid_size=20), AEConfig(grid_size=20), checkpoint_for(ae), batch_size=2)
    with pytest.raises(ValueError, match="needs a trained"):
        make_env(NavConfig(), ae, None, batch_size=2)
