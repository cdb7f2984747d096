"""Time to a given success: this pipeline's DDPG against Stable-Baselines3's DDPG, with the
paper's networks and hyperparameters, judged by the same held-out evaluation.

    pip install -e ".[bench]"                       # stable-baselines3: optional, never a core dependency
    python -m aenav.bench.side_by_side              # runs this comparison with the other speed figures

Both learners train on the same task for the same frames at one gradient update per env
step (ours: 8 batched robots, 64 updates per 64 frames; SB3: the Gymnasium env, one robot,
``train_freq=1``), both are evaluated every ``eval_every`` frames on the same 200 held-out
episodes (aenav's ``Evaluator``), and both clocks include those evaluations.

SB3 differs from the paper in ways its API fixes, so they are adapted here: one activation
for actor and critic (the critic is rebuilt with ReLU), one learning rate (each optimiser is
given its own), noise that does not decay (a per-episode decaying ``ActionNoise``). Its
actions live in [-1, 1] and are scaled to [-π, π], so its noise σ is the paper's σ / π.
"""

from __future__ import annotations

import math
import tempfile
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch
from tensordict.nn import TensorDictModule
from torch import nn

from aenav.config import TrainConfig
from aenav.encoders.provider import resolve_autoencoder
from aenav.envs.factory import make_env
from aenav.envs.gym_env import NavGymEnv
from aenav.envs.gym_features import FeatureObservation
from aenav.training.evaluator import Evaluator
from aenav.training.loop import train

ACTIVATIONS = {"tanh": nn.Tanh, "relu": nn.ReLU}


def first_reaching(evaluations: list[dict], success: float) -> dict | None:
    """The first evaluation whose success is at least ``success`` (``None``: never)."""
    return next((e for e in evaluations if e["success"] >= success), None)


def train_pipeline(run: TrainConfig) -> list[dict]:
    """This pipeline's evaluations (frames, episodes, seconds, success …) over one run."""
    with tempfile.TemporaryDirectory() as tmp:
        return train(run, Path(tmp))["evaluations"]


def train_sb3(run: TrainConfig) -> list[dict]:
    """SB3 DDPG on the Gymnasium env for ``run.train.total_frames`` frames, with evaluations
    every ``run.train.eval_every`` frames by the pipeline's own ``Evaluator``."""
    from stable_baselines3 import DDPG
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.noise import ActionNoise
    from stable_baselines3.common.policies import ContinuousCritic
    from stable_baselines3.td3.policies import TD3Policy

    agent, nav = run.agent, run.env.task
    if agent.name != "ddpg" or run.env.action != "heading" or run.env.reward != "task":
        raise ValueError(
            f"the SB3 comparison is of the paper's DDPG: agent.name=ddpg, action=heading, reward=task "
            f"(got {agent.name}, {run.env.action}, {run.env.reward})"
        )
    if agent.actor_activation not in ACTIVATIONS or agent.critic_activation not in ACTIVATIONS:
        raise ValueError(f"activations must be among {sorted(ACTIVATIONS)}")
    torch.set_num_threads(run.train.threads)
    torch.manual_seed(run.seed)
    checkpoint = resolve_autoencoder(run.obs, run.ae, nav, Path(tempfile.gettempdir()), device="cpu")
    env = FeatureObservation(NavGymEnv(**asdict(nav)), run.obs, checkpoint)  # truncates at max_steps itself
    eval_env = make_env(nav, run.obs, checkpoint, batch_size=run.train.eval_episodes, seed=run.train.eval_seed,
                        for_agent=True)  # fmt: skip
    evaluate = Evaluator(eval_env, run.train.eval_seed, nav.max_steps)

    class PaperPolicy(TD3Policy):
        """The paper's critic activation (SB3 gives both networks the actor's)."""

        def make_critic(self, features_extractor=None) -> ContinuousCritic:
            kwargs = {**self.critic_kwargs, "activation_fn": ACTIVATIONS[agent.critic_activation]}
            return ContinuousCritic(**self._update_features_extractor(kwargs, features_extractor)).to(self.device)

    class PaperDDPG(DDPG):
        """Adam at the paper's two learning rates (SB3 has one for both)."""

        def _update_learning_rate(self, optimizers) -> None:
            for optimiser, lr in zip(optimizers, (agent.actor_lr, agent.critic_lr), strict=True):
                for group in optimiser.param_groups:
                    group["lr"] = lr

    class EpisodeDecayNoise(ActionNoise):
        """σ0 · decay^episodes, in SB3's [-1, 1] action units; SB3 calls ``reset`` per finished episode."""

        def __init__(self) -> None:
            super().__init__()
            self.episodes, self.rng = 0, np.random.default_rng(run.seed)

        def __call__(self) -> np.ndarray:
            sigma = agent.noise_std * agent.noise_decay**self.episodes / math.pi
            return self.rng.normal(0.0, sigma, size=1).astype(np.float32)

        def reset(self) -> None:
            self.episodes += 1

    model = PaperDDPG(
        PaperPolicy, env, learning_rate=agent.actor_lr, buffer_size=agent.buffer_size,
        learning_starts=agent.init_random_frames, batch_size=agent.batch_size, tau=agent.tau, gamma=agent.gamma,
        train_freq=1, gradient_steps=1, action_noise=EpisodeDecayNoise(), seed=run.seed, device="cpu",
        policy_kwargs={"net_arch": {"pi": list(agent.actor_hidden), "qf": list(agent.critic_hidden)},
                       "activation_fn": ACTIVATIONS[agent.actor_activation]},
    )  # fmt: skip
    actor = TensorDictModule(_Scaled(model.actor, math.pi), in_keys=["observation"], out_keys=["action"])
    evaluations: list[dict] = []

    class Evaluate(BaseCallback):
        def _on_training_start(self) -> None:
            self.started, self.next, self.episodes = time.perf_counter(), run.train.eval_every, 0

        def _on_step(self) -> bool:
            self.episodes += int(np.sum(self.locals["dones"]))
            last = self.num_timesteps >= run.train.total_frames
            if self.num_timesteps >= self.next or last:
                self.next += run.train.eval_every
                at = {"frames": self.num_timesteps, "episodes": self.episodes}
                evaluations.append({**at, **evaluate(actor), "seconds": time.perf_counter() - self.started})
            return True

    model.learn(run.train.total_frames, callback=Evaluate())
    return evaluations


class _Scaled(nn.Module):
    """SB3's actor outputs tanh in [-1, 1]; the env takes radians in [-π, π]."""

    def __init__(self, actor: nn.Module, high: float) -> None:
        super().__init__()
        self.actor, self.high = actor, high

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        return self.high * self.actor(observation)
