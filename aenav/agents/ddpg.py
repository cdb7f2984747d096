"""DDPG from TorchRL parts: ``DDPGLoss`` (TD(0)), ``SoftUpdate``, two Adam groups."""

from __future__ import annotations

from dataclasses import dataclass

from tensordict import TensorDict, TensorDictBase
from torchrl.envs import EnvBase
from torchrl.objectives import DDPGLoss

from aenav.agents.base import OffPolicyAgent, make_networks, shared_parts
from aenav.agents.config import AgentConfig


@dataclass(kw_only=True)
class DDPGAgent(OffPolicyAgent):
    """The paper's DDPG: critic and actor every update, the soft target update every C-th."""

    loss: DDPGLoss
    target_update_every: int
    """C of Table 6: soft-update the targets after every C-th gradient update."""

    def update(self, batch: TensorDictBase) -> TensorDictBase:
        """One gradient step on critic and actor (``DDPGLoss.forward``'s two halves, in its order)."""
        value_loss, actor_loss, pred_value = self.losses(batch, True)
        self._descend(actor_loss + value_loss)
        self.updates += 1
        if self.updates % self.target_update_every == 0:
            self.target_updater.step()
        return TensorDict({"loss_value": value_loss.detach(), "loss_actor": actor_loss.detach(),
                           "pred_value": pred_value.detach()})  # fmt: skip


def build_ddpg(cfg: AgentConfig, env: EnvBase) -> DDPGAgent:
    """The paper's DDPG (with ``agent=ddpg_*``)."""
    actor, critic, action_spec = make_networks(cfg, env)
    loss = DDPGLoss(actor, critic, delay_actor=True, delay_value=True, loss_function="l2")
    parts = shared_parts(cfg, actor, action_spec, loss, loss.value_network_params, ("loss_value", "loss_actor"))
    return DDPGAgent(**parts, target_update_every=cfg.target_update_every)
