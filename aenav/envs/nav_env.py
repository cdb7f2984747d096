"""``NavEnv``: the navigation task as a batched TorchRL environment.

A thin adapter: the rules are :class:`aenav.task.NavTask`'s; this class only
holds the current :class:`~aenav.task.NavState`, declares the specs and moves
tensors in and out of TensorDicts. Batch size ``[B]``, partial resets through
``"_reset"``, reproducible through :meth:`set_seed`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import fields

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import EnvBase

from aenav.task import NavConfig, NavState, NavTask
from aenav.task.outcomes import EVENTS

EVENT_KEYS = EVENTS
"""Per-step event flags (:data:`aenav.task.outcomes.EVENTS`), reported beside ``terminated`` /
``truncated`` so that metrics are counted, never inferred from the reward."""


class NavEnv(EnvBase):
    """Batched map-navigation env (TASK.md).

    Args:
        config: the task's parameters; keyword ``overrides`` replace single fields
            (``NavEnv(grid_size=20, moving=True)``).
        batch_size: B, the number of robots stepped at once.
        maps: optional user grids (see :class:`~aenav.task.NavTask`).
        device: where the task and every output tensor live.
        seed: seeds the env's generator; ``None`` draws one.

    Observations: ``grid`` ``[B, N, N]`` float 0/1, ``position`` and ``target``
    ``[B, 2]`` in metres, event flags ``[B, 1]`` bool. Action: ``[B, 1]`` heading
    in radians (any real number is wrapped; NaN/inf raise).
    """

    batch_locked = True

    def __init__(
        self,
        config: NavConfig | None = None,
        *,
        batch_size: int = 1,
        maps: torch.Tensor | Sequence | None = None,
        device: torch.device | str = "cpu",
        seed: int | None = None,
        **overrides,
    ) -> None:
        if isinstance(batch_size, bool) or not isinstance(batch_size, int) or batch_size < 1:
            raise ValueError(f"batch_size must be a positive integer, got {batch_size!r}")
        config = config if config is not None else NavConfig()
        if overrides:
            config = NavConfig(**{**config.to_dict(), **overrides})
        super().__init__(device=device, batch_size=torch.Size([batch_size]))
        self.task = NavTask(config, maps=maps, device=self.device, seed=seed)
        self.config = config
        self._state: NavState | None = None
        self._make_specs()

    def _make_specs(self) -> None:
        cfg, shape, dev = self.config, self.batch_size, self.device
        n, size, d0 = cfg.grid_size, cfg.map_size, cfg.step_size
        flag = Categorical(2, shape=(*shape, 1), dtype=torch.bool, device=dev)
        self.observation_spec = Composite(
            grid=Bounded(0.0, 1.0, shape=(*shape, n, n), dtype=torch.float32, device=dev),
            # After a step that leaves the map the robot is at most d0 outside it.
            position=Bounded(-d0, size + d0, shape=(*shape, 2), dtype=torch.float32, device=dev),
            target=Bounded(0.0, size, shape=(*shape, 2), dtype=torch.float32, device=dev),
            **{key: flag.clone() for key in EVENT_KEYS},
            shape=shape,
            device=dev,
        )
        self.action_spec = Bounded(-math.pi, math.pi, shape=(*shape, 1), dtype=torch.float32, device=dev)
        self.reward_spec = Unbounded(shape=(*shape, 1), dtype=torch.float32, device=dev)
        self.done_spec = Composite(
            done=flag.clone(), terminated=flag.clone(), truncated=flag.clone(), shape=shape, device=dev
        )

    @property
    def state(self) -> NavState:
        """The current batch of episodes (read-only; call ``reset`` first)."""
        if self._state is None:
            raise RuntimeError("NavEnv has no state yet: call reset() first")
        return self._state

    def snapshot(self) -> dict:
        """The episodes in flight and the generator: what a training checkpoint needs to go on exactly."""
        return {
            "state": {f.name: getattr(self.state, f.name).cpu() for f in fields(NavState)},
            **self.task.sampler_state(),
        }

    def restore(self, snapshot: dict) -> None:
        self._state = NavState(**{k: v.to(self.device) for k, v in snapshot["state"].items()})
        self.task.load_sampler_state(snapshot)

    def _set_seed(self, seed: int | None) -> None:
        self.task.seed(seed)

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        mask = None if tensordict is None else tensordict.get("_reset", None)
        if self._state is None or mask is None:
            self._state = self.task.reset(self.batch_size[0])
        else:
            self._state = self.task.reset_rows(self._state, mask.reshape(-1))
        false = torch.zeros((*self.batch_size, 1), dtype=torch.bool, device=self.device)
        return self._output(self._state, {k: false for k in (*EVENT_KEYS, "done", "terminated", "truncated")})

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        self._state, result = self.task.step(self.state, tensordict.get("action"))
        terminated = result.terminated[:, None]
        truncated = result.truncated[:, None]
        return self._output(
            self._state,
            {
                "reward": result.reward[:, None],
                "done": terminated | truncated,
                "terminated": terminated,
                "truncated": truncated,
                **{key: getattr(result, key)[:, None] for key in EVENT_KEYS},
            },
        )

    def _output(self, state: NavState, entries: dict[str, torch.Tensor]) -> TensorDict:
        entries.update(grid=state.grid, position=state.position, target=state.target)
        return TensorDict(entries, batch_size=self.batch_size, device=self.device)
