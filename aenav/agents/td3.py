"""TD3 from TorchRL parts: ``TD3Loss`` (twin critics, target-policy smoothing), delayed actor
and target updates, one Adam with actor and critic groups."""

from __future__ import annotations

from dataclasses import dataclass

from tensordict import TensorDict, TensorDictBase
from torchrl.envs import EnvBase
from torchrl.objectives import TD3Loss

from aenav.agents.config import AgentConfig
from aenav.agents.ddpg import DDPGAgent, assemble, make_networks


@dataclass
class TD3Agent(DDPGAgent):
    """Same interface as :class:`DDPGAgent`; ``target_update_every`` is TD3's policy delay."""

    def update(self, batch: TensorDictBase) -> TensorDictBase:
        """A critic step every update; an actor step and the soft target update every
        ``target_update_every``-th (the actor's gradients never reach the critics: TD3Loss
        reads them through detached parameters, so one optimiser serves both)."""
        value_loss, metadata = self.loss.value_loss(batch)
        losses = {"loss_value": value_loss.detach(), "pred_value": metadata["pred_value"].detach()}
        self.updates += 1
        total = value_loss
        if self.updates % self.target_update_every == 0:
            actor_loss, _ = self.loss.actor_loss(batch)
            total = total + actor_loss
            losses["loss_actor"] = actor_loss.detach()
        total.backward()
        self.optimiser.step()
        self.optimiser.zero_grad(set_to_none=True)
        if "loss_actor" in losses:
            self.target_updater.step()
        return TensorDict(losses)


def build_td3(cfg: AgentConfig, env: EnvBase) -> TD3Agent:
    actor, critic, action_spec = make_networks(cfg, env)
    loss = TD3Loss(
        actor, critic, action_spec=action_spec, num_qvalue_nets=2, policy_noise=cfg.policy_noise,
        noise_clip=cfg.noise_clip, loss_function="l2", delay_actor=True, delay_qvalue=True,
    )  # fmt: skip
    return assemble(TD3Agent, cfg, actor, action_spec, loss, lambda lm: lm.qvalue_network_params, cfg.policy_delay)
