"""The timed workloads of the env benchmarks: the task core, ``NavEnv`` and the Gymnasium env."""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
import torch

import aenav
from aenav.bench.common import median_rate
from aenav.envs import NavEnv
from aenav.task import NavConfig, NavTask


def bench_core(moving: bool, batch: int, calls: int, repeats: int) -> dict:
    task = NavTask(NavConfig(moving=moving), seed=0)
    holder = {"state": task.reset(batch)}
    headings = (torch.rand(64, batch, generator=torch.Generator().manual_seed(0)) * 2 - 1) * math.pi
    counter = [0]

    def run() -> None:
        counter[0] += 1
        holder["state"], _ = task.step(holder["state"], headings[counter[0] % 64])

    return median_rate(run, batch, calls, repeats)


def bench_env_step(moving: bool, batch: int, calls: int, repeats: int) -> dict:
    env = NavEnv(batch_size=batch, moving=moving, seed=0)
    td = env.reset()
    headings = (torch.rand(64, batch, 1, generator=torch.Generator().manual_seed(0)) * 2 - 1) * math.pi
    counter = [0]

    def run() -> None:
        counter[0] += 1
        td["action"] = headings[counter[0] % 64]
        env.step(td)

    return median_rate(run, batch, calls, repeats)


def bench_env_rollout(moving: bool, batch: int, calls: int, repeats: int) -> dict:
    env = NavEnv(batch_size=batch, moving=moving, seed=0)
    holder = {"td": env.reset()}
    headings = (torch.rand(64, batch, 1, generator=torch.Generator().manual_seed(0)) * 2 - 1) * math.pi
    counter = [0]

    def run() -> None:
        counter[0] += 1
        td = holder["td"]
        td["action"] = headings[counter[0] % 64]
        _, holder["td"] = env.step_and_maybe_reset(td)

    return median_rate(run, batch, calls, repeats)


def bench_gym(moving: bool, calls: int, repeats: int) -> dict:
    env = gym.make(aenav.GYM_ID, moving=moving)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-np.pi, np.pi, size=(1024, 1)).astype(np.float32)
    counter = [0]

    def run() -> None:
        counter[0] += 1
        _, _, terminated, truncated, _ = env.step(actions[counter[0] % 1024])
        if terminated or truncated:
            env.reset()

    return median_rate(run, 1, calls, repeats)
