"""Training rewards: the task's own (TASK.md) or progress toward the goal.

The task's −distance reward is dense but says nothing about the step just taken; the
progress reward (d_prev − d_new)/d0 ∈ [−1, 1] credits each step with what it gained, and
its sum along an episode telescopes to the distance covered, so a shortest path is also
the best return. Terminal events add ±``terminal``; ``step_cost`` is taken every step, so
that going round in circles (zero progress) costs something. Evaluation never reads rewards (it
counts the step's events), so the shaping changes what is learnt, not what is measured."""

from __future__ import annotations

from tensordict import TensorDictBase
from torchrl.envs import Transform

REWARDS = ("task", "progress")


class ProgressReward(Transform):
    """Replaces ``reward`` on every step; reads the step's input ``position`` (kept by the collector)."""

    def __init__(self, step_size: float, terminal: float, step_cost: float = 0.0) -> None:
        super().__init__(in_keys=["position", "target"], out_keys=["reward"])
        self.step_size, self.terminal, self.step_cost = step_size, terminal, step_cost

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> TensorDictBase:
        target = next_tensordict.get("target")
        before = (tensordict.get("position") - target).norm(dim=-1, keepdim=True)
        after = (next_tensordict.get("position") - target).norm(dim=-1, keepdim=True)
        failed = next_tensordict.get("collision") | next_tensordict.get("out_of_map")
        reward = (before - after) / self.step_size - self.step_cost
        reward = reward + self.terminal * (next_tensordict.get("success").to(reward.dtype) - failed.to(reward.dtype))
        next_tensordict.set("reward", reward.to(next_tensordict.get("reward").dtype))
        return next_tensordict

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        return tensordict_reset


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
