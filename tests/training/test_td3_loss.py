"""``LoopedTD3Loss`` (critics called in turn, the actor loss on the first critic only) gives TorchRL's
``TD3Loss`` losses and gradients, on the same parameters, batch and target-policy noise."""

from __future__ import annotations

import torch
from torchrl.objectives import TD3Loss, ValueEstimators

from aenav.agents import AgentConfig
from aenav.agents.base import make_networks
from aenav.agents.td3 import LoopedTD3Loss
from aenav.encoders.config import ObsConfig
from aenav.envs.factory import make_env
from aenav.task import NavConfig


def _loss(cls, actor, critic, spec):
    loss = cls(actor, critic, action_spec=spec, num_qvalue_nets=2, policy_noise=0.2, noise_clip=0.5,
               loss_function="l2", delay_actor=True, delay_qvalue=True)  # fmt: skip
    loss.make_value_estimator(ValueEstimators.TD0, gamma=0.9)
    return loss


def test_looped_td3_loss_is_torchrl_td3_loss():
    env = make_env(NavConfig(grid_size=10), ObsConfig(kind="raw"), None, batch_size=4, seed=0, for_agent=True,
                   action="vector")  # fmt: skip
    torch.manual_seed(0)
    actor, critic, spec = make_networks(AgentConfig(name="td3", actor_hidden=[16], critic_hidden=[16]), env)
    batch = env.rollout(6, break_when_any_done=False).reshape(-1)
    batch["action"] = torch.rand_like(batch["action"]) * 2 - 1
    results = []
    for cls in (TD3Loss, LoopedTD3Loss):
        loss = _loss(cls, actor, critic, spec)
        with torch.no_grad():  # the twin critics and the targets: different, and the same in both losses
            for k, params in enumerate((loss.qvalue_network_params, loss.target_qvalue_network_params)):
                torch.manual_seed(10 + k)
                for p in params.values(include_nested=True, leaves_only=True):
                    p.copy_(torch.randn_like(p))
        torch.manual_seed(3)
        value, meta = loss.value_loss(batch.clone())
        actor_loss, _ = loss.actor_loss(batch.clone())
        params = [p for p in loss.parameters() if p.requires_grad]
        grads = {}
        for name, total in (("value", value), ("actor", actor_loss)):
            got = torch.autograd.grad(total, params, allow_unused=True, retain_graph=True)
            grads[name] = [torch.zeros_like(p) if g is None else g for p, g in zip(params, got, strict=True)]
        results.append((value, actor_loss, meta["pred_value"], grads))
    (v0, a0, q0, g0), (v1, a1, q1, g1) = results
    torch.testing.assert_close(v1, v0)
    torch.testing.assert_close(a1, a0)
    torch.testing.assert_close(q1, q0)
    assert q0.shape[0] == 2 and not torch.allclose(q0[0], q0[1])  # two critics, really different
    for name in g0:
        for x, y in zip(g0[name], g1[name], strict=True):
            torch.testing.assert_close(y, x)
