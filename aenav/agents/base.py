"""What DDPG and TD3 share: the actor and its exploration noise, one Adam with actor and critic
groups, TorchRL's soft target update, a TD(0) value estimator and the update counter."""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field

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


Losses = tuple[torch.Tensor, "torch.Tensor | None", torch.Tensor]
"""One update's value loss, actor loss (``None`` on a step without the actor) and predicted Q."""


def step_losses(loss: LossModule, halves: tuple[str, str], batch: TensorDictBase, with_actor: bool) -> Losses:
    """The loss's value half and, when ``with_actor``, its actor half (``halves``: their method names),
    in the order of the loss's own ``forward``. A plain function of the loss module, so that one
    compiled form serves every agent of a kind: TorchDynamo treats modules as inputs, not constants."""
    value_loss, metadata = getattr(loss, halves[0])(batch)
    actor_loss = getattr(loss, halves[1])(batch)[0] if with_actor else None
    return value_loss, actor_loss, metadata["pred_value"]


def _value_and_actor_losses(loss: LossModule, halves: tuple[str, str], batch: TensorDictBase) -> Losses:
    return step_losses(loss, halves, batch, True)


def _value_losses(loss: LossModule, halves: tuple[str, str], batch: TensorDictBase) -> Losses:
    return step_losses(loss, halves, batch, False)


@functools.cache
def compiled_step_losses() -> Callable[..., Losses]:
    """:func:`step_losses` through ``torch.compile``, one compiled function per kind of step (with and
    without the actor), so that each call checks the guards of one graph only: TorchDynamo caches
    graphs per code object and tries a code object's graphs in turn, each against a few thousand
    guards over the loss module's TensorDicts. Random draws (TD3's target-policy noise) come from
    torch's generator, as in eager mode, not from inductor's own: a seeded run draws the same noise."""
    # dynamic=False: every shape is fixed within a run, and a second agent in the same process (another
    # batch size) must get its own static graph, not turn both into one slower dynamic-shape graph.
    compiled = {
        with_actor: torch.compile(fn, dynamic=False, options={"fallback_random": True})
        for with_actor, fn in ((True, _value_and_actor_losses), (False, _value_losses))
    }

    def run(loss: LossModule, halves: tuple[str, str], batch: TensorDictBase, with_actor: bool) -> Losses:
        try:
            return compiled[with_actor](loss, halves, batch)
        except torch._dynamo.exc.BackendCompilerFailed as err:  # e.g. no working C++ compiler on a CPU
            raise RuntimeError(
                f"train.compile=true: torch.compile could not build the update on this machine ({err}); "
                "run with train.compile=false"
            ) from err

    return run


GUARDED_CALLS = 3
"""Compiled calls of each kind per agent run with every guard checked, before the later calls check
only the guards that tell compiled graphs apart (:meth:`OffPolicyAgent.compile`)."""


@dataclass(kw_only=True)
class OffPolicyAgent:
    """An off-policy actor-critic agent over a TorchRL loss, called in its two halves (the value
    loss and the actor loss, as the loss's own ``forward`` does), so that an algorithm can step its
    actor less often than its critic; :meth:`update` is the algorithm's.

    Both halves of one update run in one call, :meth:`losses`, which :meth:`compile` turns into one
    graph per kind of step (with and without the actor): the loss's Python (parameter swaps,
    TensorDict reads and writes, the value estimator) is traced away, and each update pays one
    compiled call's overhead instead of two."""

    actor: TensorDictSequential  # deterministic policy: observation -> action
    exploration: EpisodeDecayGaussian
    policy: TensorDictSequential  # actor + exploration noise, for the collector
    loss: LossModule
    halves: tuple[str, str]
    """The names of the loss's value-loss and actor-loss methods."""
    target_updater: SoftUpdate
    optimiser: torch.optim.Optimizer
    updates: int = 0
    compiled: bool = False
    _guarded_calls: dict[bool, int] = field(default_factory=lambda: {True: 0, False: 0}, repr=False)

    def losses(self, batch: TensorDictBase, with_actor: bool) -> Losses:
        if not self.compiled:
            return step_losses(self.loss, self.halves, batch, with_actor)
        if self._guarded_calls[with_actor] < GUARDED_CALLS:
            self._guarded_calls[with_actor] += 1
            return compiled_step_losses()(self.loss, self.halves, batch, with_actor)
        with torch.compiler.set_stance("default", skip_guard_eval_unsafe=True):
            return compiled_step_losses()(self.loss, self.halves, batch, with_actor)

    def compile(self) -> OffPolicyAgent:
        """Run :meth:`losses` through ``torch.compile``: each kind of step compiles on its first call
        (seconds to tens of seconds, once per process); the updates are the eager ones up to float
        reordering.

        Checking a graph's guards (a few thousand, over the loss module's TensorDicts) is a sizeable
        share of a small network's update on a CPU, and nothing they check changes during a run: the
        loss module, its settings and the batch's keys and shapes are fixed. So each agent's first
        :data:`GUARDED_CALLS` calls of each kind run with every guard checked, compiling whatever graph
        they need (another agent's graph is never reused for this one's settings), and its later calls
        check only the guards that tell the graphs already compiled apart
        (``torch.compiler.set_stance(skip_guard_eval_unsafe=True)``). Changing the loss module's
        settings in place after that is not supported: build a new agent."""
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
    actor = make_actor(obs_dim, action_spec, cfg.actor_hidden, cfg.actor_activation, cfg.actor_start).to(env.device)
    critic = make_critic(obs_dim, action_spec.shape[-1], cfg.critic_hidden, cfg.critic_activation).to(env.device)
    return actor, critic, action_spec


def shared_parts(
    cfg: AgentConfig, actor, action_spec, loss: LossModule, critic_params, halves: tuple[str, str]
) -> dict:
    """The fields every agent is built with, around a TD(0) loss (``halves``: its value and actor losses' names)."""
    loss.make_value_estimator(ValueEstimators.TD0, gamma=cfg.gamma)
    exploration = EpisodeDecayGaussian(action_spec, cfg.noise_std, cfg.noise_decay)
    return {
        "actor": actor,
        "exploration": exploration,
        "policy": TensorDictSequential(actor, exploration),
        "loss": loss,
        "halves": halves,
        "target_updater": SoftUpdate(loss, tau=cfg.tau),
        "optimiser": make_optimiser(loss.actor_network_params, critic_params, cfg),
    }
