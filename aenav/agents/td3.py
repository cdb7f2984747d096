"""TD3 from TorchRL parts: ``TD3Loss`` (twin critics, target-policy smoothing), delayed actor
and target updates, one Adam with actor and critic groups."""

from __future__ import annotations

from dataclasses import dataclass

from tensordict import TensorDict, TensorDictBase
from torchrl.envs import EnvBase
from torchrl.objectives import TD3Loss

from aenav.agents.base import OffPolicyAgent, make_networks, shared_parts
from aenav.agents.config import AgentConfig


@dataclass(kw_only=True)
class TD3Agent(OffPolicyAgent):
    """A critic step every update; an actor step and the soft target update every ``policy_delay``-th."""

    loss: TD3Loss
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
    loss = TD3Loss(
        actor, critic, action_spec=action_spec, num_qvalue_nets=2, policy_noise=cfg.policy_noise,
        noise_clip=cfg.noise_clip, loss_function="l2", delay_actor=True, delay_qvalue=True,
    )  # fmt: skip
    parts = shared_parts(cfg, actor, action_spec, loss, loss.qvalue_network_params, ("value_loss", "actor_loss"))
    return TD3Agent(**parts, policy_delay=cfg.policy_delay)
