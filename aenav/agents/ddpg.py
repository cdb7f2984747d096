"""DDPG from TorchRL parts: ``DDPGLoss`` (TD(0)), ``SoftUpdate``, two Adam groups."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictSequential
from torchrl.envs import EnvBase
from torchrl.objectives import DDPGLoss, SoftUpdate, ValueEstimators

from aenav.agents.config import AgentConfig
from aenav.agents.exploration import EpisodeDecayGaussian
from aenav.agents.networks import make_actor, make_critic


@dataclass
class DDPGAgent:
    actor: TensorDictSequential  # deterministic policy: observation -> action
    exploration: EpisodeDecayGaussian
    policy: TensorDictSequential  # actor + exploration noise, for the collector
    loss: DDPGLoss
    target_updater: SoftUpdate
    optimiser: torch.optim.Optimizer
    target_update_every: int
    updates: int = 0
    loss_fn: Callable[[TensorDictBase], TensorDictBase] | None = None

    def compile(self) -> DDPGAgent:
        """``torch.compile`` the loss (the Python-heavy part of an update); costs ~20 s once."""
        self.loss_fn = torch.compile(self.loss)
        return self

    def update(self, batch: TensorDictBase) -> TensorDictBase:
        """One gradient step on critic and actor, then (every C steps) the soft target update."""
        losses = self.loss(batch) if self.loss_fn is None else self.loss_fn(batch)
        (losses["loss_actor"] + losses["loss_value"]).backward()
        self.optimiser.step()
        self.optimiser.zero_grad(set_to_none=True)
        self.updates += 1
        if self.updates % self.target_update_every == 0:
            self.target_updater.step()
        return losses.detach()


def make_optimiser(actor_params, critic_params, cfg: AgentConfig) -> torch.optim.Adam:
    """One Adam, two groups (actor and critic learning rates)."""

    def trainable(params):  # TanhModule's bounds are buffers, not parameters
        return [p for p in params.flatten_keys().values() if p.requires_grad]

    return torch.optim.Adam(
        [
            {"params": trainable(actor_params), "lr": cfg.actor_lr},
            {"params": trainable(critic_params), "lr": cfg.critic_lr},
        ],
        fused=True,  # one kernel for all parameters: ~3x faster steps than the per-tensor loop on CPU
    )


def make_networks(cfg: AgentConfig, env: EnvBase):
    """Actor and critic on the env's device, shaped by its observation and action specs."""
    obs_dim = env.observation_spec["observation"].shape[-1]
    action_spec = env.full_action_spec_unbatched["action"]
    actor = make_actor(obs_dim, action_spec, cfg.actor_hidden, cfg.actor_activation).to(env.device)
    critic = make_critic(obs_dim, action_spec.shape[-1], cfg.critic_hidden, cfg.critic_activation).to(env.device)
    return actor, critic, action_spec


def assemble(agent_class, cfg: AgentConfig, actor, action_spec, loss, critic_params, target_update_every: int):
    """The agent around a TD(0) loss: exploration, soft updates, one Adam with two groups."""
    loss.make_value_estimator(ValueEstimators.TD0, gamma=cfg.gamma)
    exploration = EpisodeDecayGaussian(action_spec, cfg.noise_std, cfg.noise_decay)
    return agent_class(
        actor=actor,
        exploration=exploration,
        policy=TensorDictSequential(actor, exploration),
        loss=loss,
        target_updater=SoftUpdate(loss, tau=cfg.tau),
        optimiser=make_optimiser(loss.actor_network_params, critic_params(loss), cfg),
        target_update_every=target_update_every,
    )


def build_ddpg(cfg: AgentConfig, env: EnvBase) -> DDPGAgent:
    """The paper's DDPG (with ``agent=ddpg_*``): one loss for actor and critic, every update."""
    actor, critic, action_spec = make_networks(cfg, env)
    loss = DDPGLoss(actor, critic, delay_actor=True, delay_value=True, loss_function="l2")
    return assemble(DDPGAgent, cfg, actor, action_spec, loss, lambda lm: lm.value_network_params,
                    cfg.target_update_every)  # fmt: skip
