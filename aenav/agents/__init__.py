"""Agents assembled from TorchRL parts, chosen by ``agent.name``."""

from torchrl.envs import EnvBase

from aenav.agents.base import OffPolicyAgent
from aenav.agents.config import AgentConfig
from aenav.agents.ddpg import DDPGAgent, build_ddpg
from aenav.agents.td3 import TD3Agent, build_td3

BUILDERS = {"ddpg": build_ddpg, "td3": build_td3}


def build_agent(cfg: AgentConfig, env: EnvBase) -> OffPolicyAgent:
    """The agent ``cfg.name`` names, shaped by ``env``'s observation and action specs."""
    return BUILDERS[cfg.name](cfg, env)


__all__ = ["AgentConfig", "DDPGAgent", "OffPolicyAgent", "TD3Agent", "build_agent", "build_ddpg", "build_td3"]
