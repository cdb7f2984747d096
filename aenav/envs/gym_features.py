"""``FeatureObservation``: the agent's observation on the Gymnasium env, for libraries that
take a flat ``Box`` (Stable-Baselines3 and the like).

The features come from :func:`aenav.envs.factory.feature_transforms`, the transforms that
``NavEnv`` and :class:`aenav.Policy` use, so a policy trained on either env sees the same
vector for the same state.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch
from tensordict import TensorDict

from aenav.encoders.checkpoint import AECheckpoint
from aenav.encoders.config import ObsConfig
from aenav.envs.factory import feature_transforms


class FeatureObservation(gym.ObservationWrapper):
    """``Dict(grid, position, target)`` → ``Box`` of the features ``obs`` makes.

    Memories (``obs.history=2``, ``obs.visits``, ``obs.field``) need per-episode state that a stateless
    observation wrapper does not keep, so they are refused rather than silently dropped.
    """

    def __init__(self, env: gym.Env, obs: ObsConfig, checkpoint: AECheckpoint | None = None) -> None:
        super().__init__(env)
        if obs.history > 1 or obs.visits or obs.field:
            raise ValueError(
                f"FeatureObservation keeps no memory: obs.history={obs.history}, obs.visits={obs.visits}, "
                f"obs.field={obs.field} are not supported (use NavEnv, or aenav.Policy, for those)"
            )
        self.transforms = feature_transforms(env.unwrapped.config, obs, checkpoint)
        size = self.observation(env.observation_space.sample()).shape[0]
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(size,), dtype=np.float32)

    @torch.no_grad()
    def observation(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        td = TensorDict({key: torch.as_tensor(value)[None] for key, value in observation.items()}, batch_size=[1])
        return self.transforms(td)["observation"][0].numpy()
