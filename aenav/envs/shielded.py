"""``ShieldedNavEnv``: :class:`NavEnv` with the safety shield on every step, for training with the
shield in the loop (``env.shield=true``).

Each heading goes through :class:`aenav.shield.filter.HeadingFilter`, the same check that
``shield:`` puts around a policy at evaluation, before the task steps; the step reports
``shield_intervened`` ``[B, 1]`` (the heading was turned), which training logs as a rate and
``env.shield_penalty`` charges in the training reward (:class:`aenav.envs.reward.ShieldPenalty`),
so that the network can learn not to need the shield. The agent's own action is what the replay
buffer keeps. The filter's memory of grids restarts per robot on partial resets and travels in
checkpoints (:meth:`snapshot`).
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.data import Categorical

from aenav.envs.nav_env import NavEnv
from aenav.shield.filter import HeadingFilter
from aenav.task import NavTask

SHIELD_KEY = "shield_intervened"


class ShieldedNavEnv(NavEnv):
    """``NavEnv`` whose steps take the shield's heading (``lookahead``: its one-step-later check)."""

    def __init__(self, *args, lookahead: bool = True, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.shield = HeadingFilter(lookahead=lookahead, map_size=self.config.map_size, step_size=self.config.step_size)
        self.observation_spec[SHIELD_KEY] = Categorical(2, shape=(*self.batch_size, 1), dtype=torch.bool,
                                                        device=self.device)  # fmt: skip

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        heading = NavTask.check_heading(tensordict.get("action"), self.batch_size[0]).to(self.device)
        safe = self.shield.filter(heading, self.state.grid, self.state.position)
        out = super()._step(tensordict.clone(False).set("action", safe[:, None]))
        out.set(SHIELD_KEY, (safe != heading)[:, None])
        return out

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        mask = None if tensordict is None else tensordict.get("_reset", None)
        out = super()._reset(tensordict, **kwargs)
        if mask is None:
            self.shield.reset()
        else:
            self.shield.history.restart(mask.reshape(-1).nonzero().squeeze(1))
        out.set(SHIELD_KEY, torch.zeros((*self.batch_size, 1), dtype=torch.bool, device=self.device))
        return out

    def snapshot(self) -> dict:
        return {**super().snapshot(), "shield": self.shield.history.state_dict()}

    def restore(self, snapshot: dict) -> None:
        super().restore(snapshot)
        self.shield.history.load_state_dict(snapshot["shield"], self.device)
