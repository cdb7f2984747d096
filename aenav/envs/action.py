"""The agent's action as a 2-D vector, turned into the task's heading by ``atan2``.

A heading is periodic: −π and π are the same direction, but a tanh output and a
Q-gradient see them as far apart, so a policy that should turn "through" ±π cannot. A
vector in [-1, 1]² has no seam; the heading is its direction (the zero vector reads as
heading 0, which a trained policy never outputs exactly).

``goal_frame``: the vector is read in the frame whose x-axis points from the robot to the
target, so "head straight for the goal" is the constant output (1, 0) wherever the robot
is, and the policy learns only the detours that obstacles call for.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.data import Bounded, Composite, TensorSpec
from torchrl.envs import Transform

from aenav.task.core import wrap_angle

ACTIONS = ("heading", "vector", "goal_frame")


def vector_to_heading(
    vector: torch.Tensor, position: torch.Tensor | None = None, target: torch.Tensor | None = None
) -> torch.Tensor:
    """``[..., 2]`` → ``[..., 1]`` heading in [-π, π]; with ``position`` and ``target`` the
    vector is in the goal frame."""
    heading = torch.atan2(vector[..., 1:2], vector[..., 0:1])
    if position is None:
        return heading
    delta = target - position
    return wrap_angle(heading + torch.atan2(delta[..., 1:2], delta[..., 0:1]))


class HeadingFromVector(Transform):
    """Exposes a ``[*B, 2]`` action in [-1, 1]² and passes its heading to the env."""

    invertible = True

    def __init__(self, goal_frame: bool = False, key: str = "action") -> None:
        super().__init__(in_keys=[], out_keys=[], in_keys_inv=[key], out_keys_inv=[key])
        self.goal_frame = goal_frame

    def heading(self, vector: torch.Tensor, position: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        """The heading ``[..., 1]`` that the env is given for ``vector`` (also ``aenav.Policy``'s)."""
        return vector_to_heading(vector, position, target) if self.goal_frame else vector_to_heading(vector)

    def _inv_call(self, tensordict: TensorDictBase) -> TensorDictBase:
        key = self.in_keys_inv[0]
        heading = self.heading(tensordict.get(key), tensordict.get("position"), tensordict.get("target"))
        tensordict.set(key, heading)
        return tensordict

    def transform_action_spec(self, action_spec: TensorSpec) -> TensorSpec:
        if isinstance(action_spec, Composite):
            action_spec = action_spec.clone()
            key = self.in_keys_inv[0]
            action_spec[key] = self._vector_spec(action_spec[key])
            return action_spec
        return self._vector_spec(action_spec)

    @staticmethod
    def _vector_spec(heading: TensorSpec) -> Bounded:
        return Bounded(-1.0, 1.0, shape=(*heading.shape[:-1], 2), dtype=heading.dtype, device=heading.device)
