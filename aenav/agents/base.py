"""What DDPG and TD3 share: the actor and its exploration noise, one Adam with actor and critic
groups, TorchRL's soft target update, a TD(0) value estimator and the update counter."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictSequential
from torchrl.envs import EnvBase
from torchrl.objectives import LossModule, ValueEstimators
from torchrl.objectives import SoftUpdate as TorchRLSoftUpdate

from aenav.agents.config import AgentConfig
from aenav.agents.exploration import EpisodeDecayGaussian
from aenav.agents.networks import make_actor, make_critic


class SoftUpdate(TorchRLSoftUpdate):
    """TorchRL's soft update θ' ← (1 − τ)·θ' + τ·θ, stepped in one fused call over the parameter
    tensors, found once: TorchRL's own ``step`` walks TensorDicts of parameters on every update,
    a fixed cost that is a sizeable share of a small network's update on a CPU."""

    def __init__(self, loss: LossModule, *, tau: float) -> None:
        super().__init__(loss, tau=tau)
        pairs = []
        for key, source in self._sources.items():
            target = self._targets.get(f"target_{key}")
            for leaf in source.keys(include_nested=True, leaves_only=True):
                pairs.append((target.get(leaf).data, source.get(leaf).data))
        self._targets_list, self._sources_list = (list(side) for side in zip(*pairs, strict=True))
        self.tau = tau

    def step(self) -> None:
        torch._foreach_lerp_(self._targets_list, self._sources_list, self.tau)


LossPart = Callable[[TensorDictBase], tuple[torch.Tensor, dict]]


@dataclass(kw_only=True)
class OffPolicyAgent:
    """An off-policy actor-critic agent over a TorchRL loss, called in its two halves (the value
    loss and the actor loss, as the loss's own ``forward`` does), so that an algorithm can step its
    actor less often than its critic and each half can be compiled; :meth:`update` is the algorithm's."""

    actor: TensorDictSequential  # deterministic policy: observation -> action
    exploration: EpisodeDecayGaussian
    policy: TensorDictSequential  # actor + exploration noise, for the collector
    loss: LossModule
    value_loss: LossPart
    actor_loss: LossPart
    """The two halves as called: the loss's own methods, or their compiled forms (:meth:`compile`)."""
    target_updater: SoftUpdate
    optimiser: torch.optim.Optimizer
    updates: int = 0
    compiled: bool = False

    def compile(self) -> OffPolicyAgent:
        """``torch.compile`` both halves of the loss (each compiles on its first call, some tens of seconds)."""
        self.value_loss, self.actor_loss = torch.compile(self.value_loss), torch.compile(self.actor_loss)
        self.compiled = True
        return self

    def update(self, batch: TensorDictBase) -> TensorDictBase:
        raise NotImplementedError

    def _descend(self, total: torch.Tensor) -> None:
        total.backward()
        self.optimiser.step()
        self.optimiser.zero_grad(set_to_none=True)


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


def shared_parts(cfg: AgentConfig, actor, action_spec, loss: LossModule, critic_params, halves) -> dict:
    """The fields every agent is built with, around a TD(0) loss (``halves``: its value and actor losses)."""
    loss.make_value_estimator(ValueEstimators.TD0, gamma=cfg.gamma)
    exploration = EpisodeDecayGaussian(action_spec, cfg.noise_std, cfg.noise_decay)
    return {
        "actor": actor,
        "exploration": exploration,
        "policy": TensorDictSequential(actor, exploration),
        "loss": loss,
        "value_loss": halves[0],
        "actor_loss": halves[1],
        "target_updater": SoftUpdate(loss, tau=cfg.tau),
        "optimiser": make_optimiser(loss.actor_network_params, critic_params, cfg),
    }
