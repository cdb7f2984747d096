"""The agent's action as a 2-D vector, turned into the task's heading by ``atan2``.

A heading is periodic: −π and π are the same direction, but a tanh output and a
Q-gradient see them as far apart, so a policy that should turn "through" ±π cannot. A
vector in [-1, 1]² has no seam; the heading is its direction (the zero vector reads as
heading 0, which a trained policy never outputs exactly).

``goal_frame``: the vector is read in the frame whose x-axis points from the robot to the
target, so "head straight for the goal" is the constant output (1, 0) wherever the robot
is, and the policy learns only the detours that obstacles call for.

``route_frame``: the x-axis points at the next waypoint of the shortest route to the target
over the cells that have stayed occupied (:func:`aenav.task.route.waypoint`, replanning A*'s
heading; needs ``obs.field``, whose distance field it reads), so (1, 0) follows the route round
walls and out of rooms, and the policy learns what the route does not know: moving obstacles,
corners it clips, the robot's own offset in its cell.

``predictive_frame``: the x-axis is the heading of the ``predictive`` planner (needs
``obs.predictive``), so (1, 0) is that classical planner for moving obstacles, and the policy
learns only where it is wrong.
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.data import Bounded, Composite, TensorSpec
from torchrl.envs import Transform

from aenav.encoders.transforms import kept_moves
from aenav.task.core import wrap_angle
from aenav.task.route import ROUTE_CLEARANCE, flat_rows, route_heading

ACTIONS = ("heading", "vector", "goal_frame", "route_frame", "predictive_frame")
FRAME_KEYS = {"goal_frame": ("position", "target"), "route_frame": ("position", "target", "goal_field", "static_grid"),
              "predictive_frame": ("predictive_code",)}  # fmt: skip
"""What each frame reads from the step's input besides the action."""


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
    """Exposes a ``[*B, 2]`` action in [-1, 1]² and passes its heading to the env.

    ``frame``: ``vector`` (the world's axes), ``goal_frame`` or ``route_frame`` (see the module)."""

    invertible = True

    def __init__(
        self, frame: str = "vector", cell_size: float | None = None, key: str = "action",
        clearance: float = ROUTE_CLEARANCE,
    ) -> None:  # fmt: skip
        super().__init__(in_keys=[], out_keys=[], in_keys_inv=[key], out_keys_inv=[key])
        if frame not in ("vector", *FRAME_KEYS):
            raise ValueError(f"frame must be one of {('vector', *FRAME_KEYS)}, got {frame!r}")
        if frame == "route_frame" and cell_size is None:
            raise ValueError("frame='route_frame' needs the grid's cell_size")
        self.frame, self.cell_size, self.clearance = frame, cell_size, clearance

    def heading(self, vector: torch.Tensor, tensordict: TensorDictBase) -> torch.Tensor:
        """The heading ``[..., 1]`` that the env is given for ``vector`` when it observes
        ``tensordict`` (also ``aenav.Policy``'s)."""
        if self.frame == "vector":
            return vector_to_heading(vector)
        missing = [key for key in FRAME_KEYS[self.frame] if key not in tensordict]
        if missing:
            flag = "obs.predictive" if self.frame == "predictive_frame" else "obs.field"
            raise KeyError(f"action {self.frame!r} needs {missing} in the step's input ({flag}=true keeps them)")
        if self.frame == "predictive_frame":
            code = tensordict.get("predictive_code")
            return wrap_angle(vector_to_heading(vector) + torch.atan2(code[..., 1:2], code[..., 0:1]))
        position, target = tensordict.get("position"), tensordict.get("target")
        if self.frame == "goal_frame":
            return vector_to_heading(vector, position, target)
        code = tensordict.get("route_code", None)
        if code is not None:  # obs.route has read this observation's route already (same clearance)
            route = torch.atan2(code[..., 1:2], code[..., 0:1])
        else:
            batch = position.shape[:-1]
            keys = ("goal_field", "static_grid", "position", "target")
            flat = flat_rows([tensordict.get(key) for key in keys], len(batch))
            moves, current = kept_moves(tensordict, len(batch))
            route = route_heading(*flat, self.cell_size, self.clearance, moves=moves, current=current)
            route = route.reshape(*batch, 1)
        return wrap_angle(vector_to_heading(vector) + route)

    def _inv_call(self, tensordict: TensorDictBase) -> TensorDictBase:
        key = self.in_keys_inv[0]
        tensordict.set(key, self.heading(tensordict.get(key), tensordict))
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
