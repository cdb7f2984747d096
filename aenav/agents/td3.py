"""TD3 from TorchRL parts: ``TD3Loss`` (twin critics, target-policy smoothing), delayed actor
and target updates, one Adam with actor and critic groups."""

from __future__ import annotations

from dataclasses import dataclass

import torch
from tensordict import TensorDict, TensorDictBase, TensorDictParams
from torchrl.envs import EnvBase
from torchrl.objectives import TD3Loss

from aenav.agents.base import OffPolicyAgent, make_networks, shared_parts
from aenav.agents.config import AgentConfig


class LoopedTD3Loss(TD3Loss):
    """TorchRL's ``TD3Loss`` with its critics called one after another instead of through ``vmap``,
    and its actor loss reading only the first critic, the one it uses.

    Why: on a CPU, ``vmap`` over the critics' stacked parameters becomes batched matrix products over
    an expanded input, slower than one plain product per critic (it dominated a profile of the compiled update);
    and ``TD3Loss.actor_loss`` evaluates every critic, forwards and backwards, to keep the first.
    The losses are ``TD3Loss``'s up to float reordering, the target-policy noise the same draws."""

    def _make_vmap(self) -> None:
        super()._make_vmap()
        self._vmap_qvalue_network00 = self._critics_in_turn

    def _critics_in_turn(self, tensordict: TensorDictBase, params: TensorDictParams) -> TensorDictBase:
        """Critic k on ``tensordict[k]`` with ``params[k]``, stacked: the call ``vmap`` would make."""
        outputs = []
        for k in range(tensordict.shape[0]):
            with params[k].to_module(self.qvalue_network, preserve_module_state=False):
                outputs.append(self.qvalue_network(tensordict[k].clone(False)))
        return torch.stack(outputs)

    prior: torch.Tensor | None = None
    """``agent.actor_start`` when ``agent.prior_weight`` > 0: the action the actor is pulled towards."""
    prior_weight: float = 0.0

    def actor_loss(self, tensordict: TensorDictBase) -> tuple[torch.Tensor, dict]:
        """−Q₁(s, π(s)), with the critic's parameters detached, as ``TD3Loss.actor_loss``. With a prior,
        TD3+BC's form: −Q₁ / mean|Q₁| + ``prior_weight``·‖π(s) − prior‖², so that the policy leaves the
        prior (A*'s heading, in the route's frame) only where the critic sees a clear gain."""
        weights = self._maybe_get_priority_weight(tensordict)
        actor_td = tensordict.select(*self.actor_network.in_keys, strict=False)
        with self.actor_network_params.to_module(self.actor_network, preserve_module_state=False):
            actor_td = self.actor_network(actor_td)
        critic_td = actor_td.select(*self.qvalue_network.in_keys, strict=False)
        with self._cached_detach_qvalue_network_params[0].to_module(self.qvalue_network, preserve_module_state=False):
            value = self.qvalue_network(critic_td).get(self.tensor_keys.state_action_value).squeeze(-1)
        if self.prior is None:
            loss = self._reduce_loss(-value, tensordict=tensordict, weights=weights)
        else:
            away = (actor_td.get(self.tensor_keys.action) - self.prior).pow(2).sum(-1)
            scaled = -value / value.abs().mean().detach().clamp_min(1e-6) + self.prior_weight * away
            loss = self._reduce_loss(scaled, tensordict=tensordict, weights=weights)
        self._clear_weakrefs(tensordict, "actor_network_params", "qvalue_network_params",
                             "target_actor_network_params", "target_qvalue_network_params")  # fmt: skip
        return loss, {"state_action_value_actor": value.detach()}


@dataclass(kw_only=True)
class TD3Agent(OffPolicyAgent):
    """A critic step every update; an actor step and the soft target update every ``policy_delay``-th."""

    loss: LoopedTD3Loss
    policy_delay: int

    def update(self, batch: TensorDictBase) -> TensorDictBase:
        """The actor's gradients never reach the critics (TD3Loss reads them through detached
        parameters), so one optimiser serves both."""
        self.updates += 1
        actor_step = self.updates % self.policy_delay == 0
        value_loss, actor_loss, pred_value = self.losses(batch, actor_step)
        losses = {"loss_value": value_loss.detach(), "pred_value": pred_value.detach()}
        total = value_loss
        if actor_step:
            total = total + actor_loss
            losses["loss_actor"] = actor_loss.detach()
        self._descend(total)
        if actor_step:
            self.target_updater.step()
        return TensorDict(losses)


def build_td3(cfg: AgentConfig, env: EnvBase) -> TD3Agent:
    actor, critic, action_spec = make_networks(cfg, env)
    loss = LoopedTD3Loss(
        actor, critic, action_spec=action_spec, num_qvalue_nets=2, policy_noise=cfg.policy_noise,
        noise_clip=cfg.noise_clip, loss_function="l2", delay_actor=True, delay_qvalue=True,
    )  # fmt: skip
    if cfg.prior_weight > 0:
        if cfg.actor_start is None:
            raise ValueError(f"agent.prior_weight={cfg.prior_weight} pulls the actor to agent.actor_start: set it")
        loss.prior = torch.tensor(cfg.actor_start, dtype=torch.float32, device=env.device)
        loss.prior_weight = cfg.prior_weight
    parts = shared_parts(cfg, actor, action_spec, loss, loss.qvalue_network_params, ("value_loss", "actor_loss"))
    return TD3Agent(**parts, policy_delay=cfg.policy_delay)
