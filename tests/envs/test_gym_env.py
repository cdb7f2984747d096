"""The Gymnasium view: registration, the checker, and equality with NavEnv."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env

import aenav
from aenav.envs import NavEnv


@pytest.mark.parametrize("moving", [False, True])
def test_gym_make_and_check_env(moving):
    env = gym.make(aenav.GYM_ID, grid_size=40, moving=moving, render_mode="rgb_array")
    check_env(env.unwrapped)
    obs, _ = env.reset(seed=0)
    assert obs["grid"].shape == (40, 40) and obs["grid"].dtype == np.float32
    assert env.action_space.shape == (1,)


def test_render_rgb_array():
    env = gym.make(aenav.GYM_ID, grid_size=20, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[-1] == 3 and frame.dtype == np.uint8


@pytest.mark.parametrize("moving", [False, True])
def test_identical_to_navenv_for_same_seed_and_actions(moving):
    seed, steps = 11, 150
    actions = np.random.default_rng(0).uniform(-np.pi, np.pi, size=(steps, 1)).astype(np.float32)
    # Bias towards the target half of the time so that successes occur too.
    genv = gym.make(aenav.GYM_ID, moving=moving, max_steps=40).unwrapped
    obs, _ = genv.reset(seed=seed)
    tenv = NavEnv(batch_size=1, moving=moving, max_steps=40)
    tenv.set_seed(seed)
    td = tenv.reset()
    ends = 0
    for t in range(steps):
        for key in ("grid", "position", "target"):
            np.testing.assert_array_equal(obs[key], td[key][0].numpy())
        heading = actions[t]
        if t % 2:
            offset = obs["target"] - obs["position"]
            heading = np.array([np.arctan2(offset[1], offset[0])], dtype=np.float32)
        obs, reward, terminated, truncated, info = genv.step(heading)
        td["action"] = torch.from_numpy(heading)[None]
        td, td_next = tenv.step_and_maybe_reset(td)
        nxt = td["next"]
        assert reward == pytest.approx(float(nxt["reward"]), abs=0)
        assert terminated == bool(nxt["terminated"]) and truncated == bool(nxt["truncated"])
        for key in ("success", "collision", "out_of_map"):
            assert info[key] == bool(nxt[key])
        if terminated or truncated:
            ends += 1
            obs, _ = genv.reset()
        td = td_next
    assert ends >= 3


def test_maps_argument():
    grid = torch.zeros(40, 40)
    grid[20, :30] = 1.0
    env = gym.make(aenav.GYM_ID, maps=grid)
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(obs["grid"], grid.numpy())
