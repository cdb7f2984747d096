"""``NavGymEnv``: a single-robot Gymnasium view of the same task core.

``gymnasium.make("aenav/Nav-v1", grid_size=40, moving=False, ...)`` builds it
(registered on ``import aenav``). It holds a batch-of-one :class:`NavState` and
calls :class:`NavTask` for every rule, so for the same seed and actions it gives
exactly the trajectories of ``NavEnv(batch_size=1)``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np
import torch

from aenav.task import NavConfig, NavState, NavTask


class NavGymEnv(gym.Env):
    """One robot; observation ``Dict(grid, position, target)``, action ``Box(-π, π, (1,))``.

    Keyword arguments are :class:`NavConfig` fields; ``maps`` gives user grids.
    ``info`` carries the step's events (``success``, ``collision``, ``out_of_map``)
    and ``steps``.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(
        self,
        *,
        maps: torch.Tensor | Sequence | None = None,
        render_mode: str | None = None,
        device: str = "cpu",
        **config: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.config = NavConfig(**config)
        self.task = NavTask(self.config, maps=maps, device=device)
        self.render_mode = render_mode
        n, size, d0 = self.config.grid_size, self.config.map_size, self.config.step_size
        self.observation_space = gym.spaces.Dict(
            grid=gym.spaces.Box(0.0, 1.0, shape=(n, n), dtype=np.float32),
            position=gym.spaces.Box(-d0, size + d0, shape=(2,), dtype=np.float32),
            target=gym.spaces.Box(0.0, size, shape=(2,), dtype=np.float32),
        )
        self.action_space = gym.spaces.Box(-math.pi, math.pi, shape=(1,), dtype=np.float32)
        self._state: NavState | None = None
        self._seeded = False

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self.task.seed(seed)
        elif not self._seeded:
            self.task.seed(int(self.np_random.integers(0, 2**62)))
        self._seeded = True
        self._state = self.task.reset(1)
        return self._observation(), {"steps": 0}

    def step(self, action):
        if self._state is None:
            raise RuntimeError("call reset() before step()")
        heading = torch.as_tensor(np.asarray(action, dtype=np.float64).reshape(-1))
        if heading.numel() != 1:
            raise ValueError(f"action must be a single heading, got shape {np.shape(action)}")
        self._state, result = self.task.step(self._state, heading.float())
        info = {
            "success": bool(result.success[0]),
            "collision": bool(result.collision[0]),
            "out_of_map": bool(result.out_of_map[0]),
            "steps": int(self._state.steps[0]),
        }
        return (
            self._observation(),
            float(result.reward[0]),
            bool(result.terminated[0]),
            bool(result.truncated[0]),
            info,
        )

    def _observation(self) -> dict[str, np.ndarray]:
        state = self._state
        return {
            "grid": state.grid[0].cpu().numpy().astype(np.float32, copy=True),
            "position": state.position[0].cpu().numpy().astype(np.float32, copy=True),
            "target": state.target[0].cpu().numpy().astype(np.float32, copy=True),
        }

    def render(self) -> np.ndarray | None:
        """An RGB image, y up: obstacles black, robot blue, target green."""
        if self.render_mode != "rgb_array" or self._state is None:
            return None
        scale = max(1, 320 // self.config.grid_size)
        grid = self._state.grid[0].cpu().numpy()[::-1]
        image = np.repeat(np.repeat(1.0 - grid, scale, 0), scale, 1)
        image = (np.stack([image] * 3, -1) * 255).astype(np.uint8)
        pixels = image.shape[0]
        for point, colour in ((self._state.target[0], (0, 170, 0)), (self._state.position[0], (0, 0, 255))):
            x, y = (point.cpu().numpy() / self.config.map_size * pixels).astype(int)
            r, c = pixels - 1 - np.clip(y, 0, pixels - 1), np.clip(x, 0, pixels - 1)
            image[max(r - 2, 0) : r + 3, max(c - 2, 0) : c + 3] = colour
        return image
