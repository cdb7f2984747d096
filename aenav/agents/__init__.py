"""Agents assembled from TorchRL parts."""

from aenav.agents.config import AgentConfig
from aenav.agents.ddpg import DDPGAgent, build_ddpg

__all__ = ["AgentConfig", "DDPGAgent", "build_ddpg"]
