"""The encoder transforms on NavEnv: outputs on reset and on step, layout, specs."""

from __future__ import annotations

import pytest
import torch
from torchrl.envs.utils import check_env_specs

from aenav.encoders.checkpoint import AECheckpoint
from aenav.encoders.config import AEConfig, ObsConfig
from aenav.encoders.training import build_model
from aenav.envs.factory import make_env
from aenav.task import NavConfig
from aenav.task.window import egocentric_patch


def checkpoint_for(ae: AEConfig | None) -> AECheckpoint | None:
    if ae is None:
        return None
    torch.manual_seed(0)
    return AECheckpoint(build_model(ae), ae.identity())


PAPER, EGO = ObsConfig(), ObsConfig(kind="ego", patch_size=7)
EGO_AE = AEConfig(kind="ego", patch_size=7, hidden=[32], code_size=8)
CASES = [
    (PAPER, AEConfig(), 14),
    (ObsConfig(kind="raw"), None, 4 + 1600),
    (EGO, EGO_AE, 12),
]


@pytest.mark.parametrize("moving", [False, True])
@pytest.mark.parametrize("obs, ae, width", CASES, ids=["paper", "raw", "ego"])
def test_specs_and_observation_width(obs, ae, width, moving):
    env = make_env(NavConfig(moving=moving), obs, checkpoint_for(ae), batch_size=4, seed=0)
    check_env_specs(env)
    assert env.observation_spec["observation"].shape == (4, width)


@pytest.mark.parametrize("grid_size", [10, 20])
def test_raw_grid_baseline_at_small_sizes(grid_size):
    env = make_env(NavConfig(grid_size=grid_size), ObsConfig(kind="raw"), None, batch_size=2, seed=0)
    check_env_specs(env)
    td = env.reset()
    assert td["observation"].shape == (2, 4 + grid_size**2)
    assert torch.equal(td["grid_cells"], td["grid"].flatten(1)) and "grid_code" not in td.keys()  # noqa: SIM118


def test_raw_cells_and_their_history_are_named_apart_from_a_code():
    obs = ObsConfig(kind="local", patch_size=5, pose="relative", history=2)
    td = make_env(NavConfig(moving=True), obs, None, batch_size=2, seed=0).reset()
    assert torch.equal(td["grid_cells"], egocentric_patch(td["grid"], td["position"], 5, 0.1).flatten(1))
    assert torch.equal(td["observation"][:, 8:], torch.cat((td["grid_cells"], td["grid_cells_prev"]), -1))
    assert "grid_code" not in td.keys()  # noqa: SIM118


def test_code_on_reset_and_on_step_matches_the_encoder():
    checkpoint = checkpoint_for(AEConfig())
    env = make_env(NavConfig(moving=True), PAPER, checkpoint, batch_size=8, seed=0)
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
    env = make_env(NavConfig(), PAPER, checkpoint_for(AEConfig()), batch_size=3, seed=1)
    td = env.reset()
    obs = td["observation"]
    assert torch.allclose(obs[:, :2], td["position"] / 2.0 - 1.0)
    assert torch.allclose(obs[:, 2:4], td["target"] / 2.0 - 1.0)
    assert torch.equal(obs[:, 4:], td["grid_code"])
    assert (obs[:, :4].abs() <= 1.0).all()


def test_ego_features_follow_the_robot():
    checkpoint = checkpoint_for(EGO_AE)
    env = make_env(NavConfig(), EGO, checkpoint, batch_size=4, seed=2)
    td = env.reset()
    patch = egocentric_patch(td["grid"], td["position"], 7, 0.1)
    assert torch.equal(td["ego_patch"], patch)
    with torch.no_grad():
        assert torch.equal(td["grid_code"], checkpoint.model.encode(patch.flatten(1)))


def test_partial_reset_recomputes_codes_of_reset_rows():
    checkpoint = checkpoint_for(AEConfig())
    env = make_env(NavConfig(), PAPER, checkpoint, batch_size=6, seed=3)
    rollout = env.rollout(40, break_when_any_done=False)
    with torch.no_grad():
        codes = checkpoint.model.encode(rollout["next", "grid"].flatten(-2))
    assert torch.allclose(rollout["next", "grid_code"], codes)
    assert torch.allclose(rollout["grid_code"], checkpoint.model.encode(rollout["grid"].flatten(-2)))
    assert rollout["next", "done"].any()


def test_encoder_weights_stay_frozen():
    env = make_env(NavConfig(), PAPER, checkpoint_for(AEConfig()), batch_size=2, seed=0)
    assert all(not p.requires_grad for p in env.transform.parameters())
    env.transform.train()
    assert not env.transform[0].encoder.training


def test_wrong_checkpoint_for_env_is_refused():
    with pytest.raises(ValueError, match="grid_size"):
        make_env(NavConfig(grid_size=20), PAPER, checkpoint_for(AEConfig()), batch_size=2)
    with pytest.raises(ValueError, match="kind: checkpoint 'ego', config 'paper'"):
        make_env(NavConfig(), PAPER, checkpoint_for(EGO_AE), batch_size=2)
    with pytest.raises(ValueError, match="patch_size: checkpoint 7, config 9"):
        make_env(NavConfig(), ObsConfig(kind="ego", patch_size=9), checkpoint_for(EGO_AE), batch_size=2)
    with pytest.raises(ValueError, match="needs a trained"):
        make_env(NavConfig(), PAPER, None, batch_size=2)
