"""Actor and critic factories (the paper's Tables 4 and 5 by default)."""

from __future__ import annotations

from collections.abc import Sequence

import torch
from tensordict.nn import TensorDictModule, TensorDictSequential
from torch import nn
from torchrl.data import Bounded
from torchrl.modules import MLP, TanhModule, ValueOperator

ACTIVATION = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU}


def make_actor(
    obs_dim: int, action_spec: Bounded, hidden: Sequence[int], activation: str, start: Sequence[float] | None = None
) -> TensorDictSequential:
    """``observation`` → MLP → ``TanhModule`` scaled to the action spec: φ = π·tanh(·) for [−π, π].

    ``start`` (``agent.actor_start``): the output layer's bias is set so that the untrained actor
    outputs that action, and its weights shrink tenfold, so that every observation starts near it."""
    body = MLP(
        in_features=obs_dim, out_features=action_spec.shape[-1], num_cells=list(hidden),
        activation_class=ACTIVATION[activation],
    )  # fmt: skip
    if start is not None:
        if len(start) != action_spec.shape[-1]:
            raise ValueError(f"agent.actor_start has {len(start)} components, the action {action_spec.shape[-1]}")
        low, high = action_spec.space.low.float().cpu(), action_spec.space.high.float().cpu()
        value = torch.tensor(start, dtype=torch.float32)
        if not ((value > low) & (value < high)).all():
            raise ValueError(f"agent.actor_start={list(start)} must lie strictly inside the action's bounds "
                             f"[{low.tolist()}, {high.tolist()}]")  # fmt: skip
        unit = 2 * (value - low) / (high - low) - 1
        out = body[-1]
        with torch.no_grad():
            out.weight.mul_(0.1)
            out.bias.copy_(torch.atanh(unit))
    return TensorDictSequential(
        TensorDictModule(body, in_keys=["observation"], out_keys=["param"]),
        TanhModule(in_keys=["param"], out_keys=["action"], spec=action_spec),
    )


def make_critic(obs_dim: int, action_dim: int, hidden: Sequence[int], activation: str) -> ValueOperator:
    """(``observation``, ``action``) → MLP → Q, linear output."""
    body = MLP(
        in_features=obs_dim + action_dim, out_features=1, num_cells=list(hidden),
        activation_class=ACTIVATION[activation],
    )  # fmt: skip
    return ValueOperator(body, in_keys=["observation", "action"])
