"""Training rewards: the task's own (TASK.md) or progress toward the goal.

The task's −distance reward is dense but says nothing about the step just taken; the
progress reward (d_prev − d_new)/d0 ∈ [−1, 1] credits each step with what it gained, and
its sum along an episode telescopes to the distance covered, so a shortest path is also
the best return. ``route_progress`` measures the same progress along the shortest route instead
of the straight line (:func:`aenav.task.route.route_distance`, from ``obs.field``'s distance
field), so that the detour round a wall or out of a room is progress too and the reward no longer
pulls the heading at the target through the wall. The goal adds ``terminal``, a collision or
leaving the map takes ``failure`` (``terminal`` unless given);
``step_cost`` is taken every step, so that going round in circles (zero progress) costs
something. Evaluation never reads rewards (it counts the step's events), so the shaping changes
what is learnt, not what is measured."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.envs import Transform

from aenav.task.route import flat_rows, route_distance

REWARDS = ("task", "progress", "route_progress")


class ProgressReward(Transform):
    """Replaces ``reward`` on every step; reads the step's input ``position`` (kept by the collector)."""

    def __init__(
        self, step_size: float, terminal: float, step_cost: float = 0.0, *, failure: float | None = None
    ) -> None:
        super().__init__(in_keys=["position", "target"], out_keys=["reward"])
        self.step_size, self.terminal, self.step_cost = step_size, terminal, step_cost
        self.failure = terminal if failure is None else failure

    def distances(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> tuple[torch.Tensor, ...]:
        """Distance to the target before and after the step, ``[*B, 1]`` each."""
        target = next_tensordict.get("target")
        before = (tensordict.get("position") - target).norm(dim=-1, keepdim=True)
        return before, (next_tensordict.get("position") - target).norm(dim=-1, keepdim=True)

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> TensorDictBase:
        before, after = self.distances(tensordict, next_tensordict)
        failed = next_tensordict.get("collision") | next_tensordict.get("out_of_map")
        reward = (before - after) / self.step_size - self.step_cost
        reward = reward + self.terminal * next_tensordict.get("success").to(reward.dtype) - self.failure * failed
        next_tensordict.set("reward", reward.to(next_tensordict.get("reward").dtype))
        return next_tensordict

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        return tensordict_reset


class RouteProgressReward(ProgressReward):
    """:class:`ProgressReward` along the shortest route: both distances are read from the field after
    the step (``goal_field``, written by :class:`aenav.encoders.transforms.GoalField`), so that a
    field that changes as moving obstacles free cells changes no step's progress by itself."""

    def __init__(self, step_size: float, terminal: float, step_cost: float = 0.0, cell_size: float = 0.1, *,
                 failure: float | None = None) -> None:  # fmt: skip
        super().__init__(step_size, terminal, step_cost, failure=failure)
        self.cell_size = cell_size

    def distances(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> tuple[torch.Tensor, ...]:
        field = next_tensordict.get("goal_field", None)
        if field is None:
            raise KeyError("reward 'route_progress' needs 'goal_field' after the step (obs.field=true writes it)")
        target = next_tensordict.get("target")
        batch = target.shape[:-1]
        field, before, after, target = flat_rows(
            (field, tensordict.get("position"), next_tensordict.get("position"), target), len(batch)
        )
        before, after = (route_distance(field, p, target, self.cell_size) for p in (before, after))
        return before.reshape(*batch, 1), after.reshape(*batch, 1)


class ShieldPenalty(Transform):
    """Takes ``penalty`` off the training reward of every step the shield turned
    (``shield_intervened``, :class:`aenav.envs.shielded.ShieldedNavEnv`): the price of needing it."""

    def __init__(self, penalty: float) -> None:
        super().__init__(in_keys=["shield_intervened"], out_keys=["reward"])
        self.penalty = penalty

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> TensorDictBase:
        reward = next_tensordict.get("reward")
        charged = reward - self.penalty * next_tensordict.get("shield_intervened").to(reward.dtype)
        next_tensordict.set("reward", charged)
        return next_tensordict

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        return tensordict_reset
