"""TD3 from TorchRL parts: ``TD3Loss`` (twin critics, target-policy smoothing), delayed actor
and target updates, one Adam with actor and critic groups."""

from __future__ import annotations

from dataclasses import dataclass

from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictSequential
from torchrl.envs import EnvBase
from torchrl.objectives import SoftUpdate, TD3Loss, ValueEstimators

from aenav.agents.config import AgentConfig
from aenav.agents.ddpg import DDPGAgent, make_optimiser
from aenav.agents.exploration import EpisodeDecayGaussian
from aenav.agents.networks import make_actor, make_critic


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
    obs_dim = env.observation_spec["observation"].shape[-1]
    action_spec = env.full_action_spec_unbatched["action"]
    actor = make_actor(obs_dim, action_spec, cfg.actor_hidden, cfg.actor_activation).to(env.device)
    critic = make_critic(obs_dim, action_spec.shape[-1], cfg.critic_hidden, cfg.critic_activation).to(env.device)
    loss = TD3Loss(
        actor, critic, action_spec=action_spec, num_qvalue_nets=2, policy_noise=cfg.policy_noise,
        noise_clip=cfg.noise_clip, loss_function="l2", delay_actor=True, delay_qvalue=True,
    )  # fmt: skip
    loss.make_value_estimator(ValueEstimators.TD0, gamma=cfg.gamma)
    exploration = EpisodeDecayGaussian(action_spec, cfg.noise_std, cfg.noise_decay)
    return TD3Agent(
        actor=actor,
        exploration=exploration,
        policy=TensorDictSequential(actor, exploration),
        loss=loss,
        target_updater=SoftUpdate(loss, tau=cfg.tau),
        optimiser=make_optimiser(loss.actor_network_params, loss.qvalue_network_params, cfg),
        target_update_every=cfg.policy_delay,
    )
