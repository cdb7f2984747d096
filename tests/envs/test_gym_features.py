"""FeatureObservation: the Gymnasium env seen through the agent's own observation transforms."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

from aenav.encoders.checkpoint import AECheckpoint
from aenav.encoders.config import AEConfig, ObsConfig
from aenav.encoders.training import build_model
from aenav.envs.factory import make_env
from aenav.envs.gym_env import NavGymEnv
from aenav.envs.gym_features import FeatureObservation
from aenav.task import NavConfig


@pytest.mark.parametrize("kind", ["paper", "raw", "local"])
def test_features_equal_the_torchrl_envs_for_the_same_episode(kind):
    nav = NavConfig(grid_size=40) if kind != "raw" else NavConfig(grid_size=10)
    obs_cfg, ae = ObsConfig(kind=kind), AEConfig()
    checkpoint = AECheckpoint(build_model(ae), ae.identity()) if kind == "paper" else None
    genv = FeatureObservation(NavGymEnv(grid_size=nav.grid_size), obs_cfg, checkpoint)
    assert isinstance(genv.observation_space, gym.spaces.Box)
    tenv = make_env(nav, obs_cfg, checkpoint, batch_size=1, seed=5, for_agent=True)
    obs, _ = genv.reset(seed=5)
    td = tenv.reset()
    assert obs.shape == genv.observation_space.shape == (td["observation"].shape[-1],)
    np.testing.assert_allclose(obs, td["observation"][0].numpy(), atol=1e-6)
    for heading in (0.3, -2.0, 1.0):
        obs, *_ = genv.step(np.array([heading], dtype=np.float32))
        td["action"] = torch.tensor([[heading]])
        td = tenv.step(td)["next"]
        if td["done"].any():
            break
        np.testing.assert_allclose(obs, td["observation"][0].numpy(), atol=1e-6)


@pytest.mark.parametrize("memory", [{"history": 2}, {"visits": True}])
def test_memories_are_refused_not_dropped(memory):
    with pytest.raises(ValueError, match="keeps no memory"):
        FeatureObservation(NavGymEnv(), ObsConfig(kind="local", **memory))
