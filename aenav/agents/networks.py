"""Actor and critic factories (the paper's Tables 4 and 5 by default)."""

from __future__ import annotations

from collections.abc import Sequence

from tensordict.nn import TensorDictModule, TensorDictSequential
from torch import nn
from torchrl.data import Bounded
from torchrl.modules import MLP, TanhModule, ValueOperator

ACTIVATION = {"tanh": nn.Tanh, "relu": nn.ReLU, "elu": nn.ELU}


def make_actor(obs_dim: int, action_spec: Bounded, hidden: Sequence[int], activation: str) -> TensorDictSequential:
    """``observation`` → MLP → ``TanhModule`` scaled to the action spec: φ = π·tanh(·) for [−π, π]."""
    body = MLP(
        in_features=obs_dim, out_features=action_spec.shape[-1], num_cells=list(hidden),
        activation_class=ACTIVATION[activation],
    )  # fmt: skip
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
