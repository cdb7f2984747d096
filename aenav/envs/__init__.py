"""The task served as environments: TorchRL (batched) and Gymnasium (one robot)."""

from aenav.envs.gym_env import NavGymEnv
from aenav.envs.nav_env import EVENT_KEYS, NavEnv

__all__ = ["EVENT_KEYS", "NavEnv", "NavGymEnv"]
