"""aenav: map-conditioned deep-RL navigation for mobile robots (TorchRL + Hydra).

Importing aenav registers the Gymnasium env ``aenav/Nav-v1``; the heavier pieces
(TorchRL's ``NavEnv``, the trained ``Policy``) load on first use.
"""

from __future__ import annotations

from typing import Any

from gymnasium.envs.registration import register, registry

from aenav.task import NavConfig, NavTask, load_map, place_centered

__version__ = "0.1.0"

GYM_ID = "aenav/Nav-v1"
if GYM_ID not in registry:
    register(id=GYM_ID, entry_point="aenav.envs.gym_env:NavGymEnv")

__all__ = ["GYM_ID", "NavConfig", "NavEnv", "NavGymEnv", "NavTask", "Policy", "load_map", "place_centered"]


def __getattr__(name: str) -> Any:
    if name == "NavEnv":
        from aenav.envs.nav_env import NavEnv

        return NavEnv
    if name == "Policy":
        from aenav.policy import Policy

        return Policy
    if name == "NavGymEnv":
        from aenav.envs.gym_env import NavGymEnv

        return NavGymEnv
    raise AttributeError(f"module 'aenav' has no attribute {name!r}")
