"""The timed workloads of the update benchmarks: this pipeline's update and a bare-torch one of the
same networks, for the paper's DDPG and for TD3 (``experiment=local_td3``), and collection."""

from __future__ import annotations

import copy
import itertools

import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from torch import nn

from aenav.agents import AgentConfig, build_agent
from aenav.bench.common import median_rate
from aenav.config import CONF_DIR, TrainConfig, register_configs
from aenav.encoders.checkpoint import AECheckpoint
from aenav.encoders.config import AEConfig, ObsConfig
from aenav.encoders.training import build_model
from aenav.encoders.transforms import ObservationLayout
from aenav.envs.factory import feature_layout, make_env
from aenav.task import NavConfig
from aenav.training.buffer import add_batch, make_buffer

FILL = 10_000
"""Random frames put in a pipeline's replay buffer before its updates are timed."""
ACTIVATIONS = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU}


def paper_env(batch: int):
    ae = AEConfig()
    checkpoint = AECheckpoint(build_model(ae), ae.identity())
    return make_env(NavConfig(), ObsConfig(), checkpoint, batch_size=batch, for_agent=True)


def paper_layout() -> ObservationLayout:
    return feature_layout(NavConfig(), ObsConfig(), AEConfig())


def td3_run() -> TrainConfig:
    """``experiment=local_td3`` as train.py composes it (the TD3 agent, its observation and action)."""
    register_configs()
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return OmegaConf.to_object(compose(config_name="train", overrides=["experiment=local_td3"]))


def td3_env(run: TrainConfig, batch: int):
    return make_env(run.env, run.obs, None, batch_size=batch, for_agent=True, **run.env.learning())


def pipeline(cfg: AgentConfig, env, layout: ObservationLayout | None, compile: bool = False):
    """``train.py``'s update: a sample from its replay buffer (``layout``: compact with linked next
    observations, as by default; ``None``: float32) and the agent's ``update``."""
    agent = build_agent(cfg, env)
    if compile:
        agent.compile()
    buffer = make_buffer(cfg.buffer_size, cfg.batch_size, layout=layout, linked=layout is not None)
    steps = max(min(cfg.buffer_size, FILL) // env.batch_size[0], 2)  # a part-full buffer samples as fast as a full one
    for batch in env.rollout(steps, break_when_any_done=False).split(2, dim=1):  # collector-sized, in order
        add_batch(buffer, batch)
    return lambda: agent.update(buffer.sample())


def mlp(sizes: list[int], activation: str) -> nn.Sequential:
    layers: list[nn.Module] = []
    for k, (a, b) in enumerate(itertools.pairwise(sizes)):
        layers.append(nn.Linear(a, b))
        if k < len(sizes) - 2:
            layers.append(ACTIVATIONS[activation]())
    return nn.Sequential(*layers)


def bare_parts(cfg: AgentConfig, obs: int, act: int, critics: int):
    actor = mlp([obs, *cfg.actor_hidden, act], cfg.actor_activation)
    qs = [mlp([obs + act, *cfg.critic_hidden, 1], cfg.critic_activation) for _ in range(critics)]
    targets = [copy.deepcopy(m) for m in (actor, *qs)]
    optimiser = torch.optim.Adam(
        [{"params": actor.parameters(), "lr": cfg.actor_lr},
         {"params": [p for q in qs for p in q.parameters()], "lr": cfg.critic_lr}],
        fused=True,  # as the pipeline's
    )  # fmt: skip
    n = cfg.buffer_size
    data = {"s": torch.randn(n, obs), "a": torch.rand(n, act), "r": torch.randn(n, 1), "s2": torch.randn(n, obs),
            "d": torch.zeros(n, 1, dtype=torch.bool)}  # fmt: skip
    online = [p for m in (actor, *qs) for p in m.parameters()]
    target = [p for m in targets for p in m.parameters()]
    return actor, qs, targets, optimiser, data, online, target


def bare_torch(cfg: AgentConfig, obs: int = 14):
    """DDPG: a = π·tanh(actor(s)) (the paper's heading), one critic, every update."""
    actor, (critic,), (actor_t, critic_t), optimiser, data, online, target = bare_parts(cfg, obs, 1, 1)

    def update() -> None:
        idx = torch.randint(0, cfg.buffer_size, (cfg.batch_size,))
        s, a, r, s2, d = (data[k][idx] for k in ("s", "a", "r", "s2", "d"))
        with torch.no_grad():
            a2 = torch.pi * torch.tanh(actor_t(s2))
            y = r + cfg.gamma * (~d) * critic_t(torch.cat([s2, a2], -1))
        value_loss = (critic(torch.cat([s, a], -1)) - y).pow(2).mean()
        critic.requires_grad_(False)
        actor_loss = -critic(torch.cat([s, torch.pi * torch.tanh(actor(s))], -1)).mean()
        critic.requires_grad_(True)
        (actor_loss + value_loss).backward()
        optimiser.step()
        optimiser.zero_grad(set_to_none=True)
        with torch.no_grad():
            torch._foreach_lerp_(target, online, cfg.tau)

    return update


def bare_torch_td3(cfg: AgentConfig, obs: int, act: int):
    """TD3: twin critics, clipped target-policy noise, actor and targets every ``policy_delay``-th update."""
    actor, (q1, q2), (actor_t, q1_t, q2_t), optimiser, data, online, target = bare_parts(cfg, obs, act, 2)
    count = [0]

    def update() -> None:
        count[0] += 1
        idx = torch.randint(0, cfg.buffer_size, (cfg.batch_size,))
        s, a, r, s2, d = (data[k][idx] for k in ("s", "a", "r", "s2", "d"))
        with torch.no_grad():
            noise = (torch.randn(cfg.batch_size, act) * cfg.policy_noise).clamp(-cfg.noise_clip, cfg.noise_clip)
            a2 = (torch.tanh(actor_t(s2)) + noise).clamp(-1.0, 1.0)
            sa2 = torch.cat([s2, a2], -1)
            y = r + cfg.gamma * (~d) * torch.minimum(q1_t(sa2), q2_t(sa2))
        sa = torch.cat([s, a], -1)
        total = (q1(sa) - y).pow(2).mean() + (q2(sa) - y).pow(2).mean()
        step_actor = count[0] % cfg.policy_delay == 0
        if step_actor:
            q1.requires_grad_(False)
            total = total - q1(torch.cat([s, torch.tanh(actor(s))], -1)).mean()
            q1.requires_grad_(True)
        total.backward()
        optimiser.step()
        optimiser.zero_grad(set_to_none=True)
        if step_actor:
            with torch.no_grad():
                torch._foreach_lerp_(target, online, cfg.tau)

    return update


def collection(calls: int, repeats: int) -> dict:
    env = paper_env(8)
    agent = build_agent(AgentConfig(), env)
    holder = {"td": env.reset()}

    def step() -> None:
        with torch.no_grad():
            _, holder["td"] = env.step_and_maybe_reset(agent.policy(holder["td"]))

    return median_rate(step, 8, calls, repeats)
