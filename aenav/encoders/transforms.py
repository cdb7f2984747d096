"""TensorDict-native observation transforms: grid → features, poses → [-1, 1], and
their concatenation into the agent's ``observation``.

    NavEnv ─► [EgoPatch] ─► GridEncoder ─► pose ObservationNorm ─► CatTensors("observation")

Each runs on step and on reset (TorchRL 0.14.1 skips a custom transform's ``_call``
on reset unless ``_reset`` is overridden, so both transforms here override it).
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torch import nn
from torchrl.data import Bounded, Composite, Unbounded
from torchrl.envs import CatTensors, Compose, ObservationNorm, Transform

from aenav.task.window import egocentric_patch

POSE_KEYS = ("position", "target")
NORMALISED_POSE_KEYS = ("position_norm", "target_norm")


class GridEncoder(Transform):
    """``grid`` (``[*B, H, W]``) → ``grid_code`` (``[*B, code]``) through a frozen encoder.

    Recomputed every step (obstacles may move), batched, without gradients. With
    ``encoder=None`` the grid is only flattened (the raw-grid baseline, ``ae=none``).
    """

    def __init__(
        self,
        encoder: nn.Module | None,
        code_size: int,
        *,
        in_key: str = "grid",
        out_key: str = "grid_code",
    ) -> None:
        super().__init__(in_keys=[in_key], out_keys=[out_key])
        self.encoder = (encoder if encoder is not None else nn.Identity()).eval().requires_grad_(False)
        self.code_size = code_size

    def _apply_transform(self, grid: torch.Tensor) -> torch.Tensor:
        with torch.no_grad():
            return self.encoder(grid.flatten(-2))

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        return self._call(tensordict_reset)

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        source = observation_spec[self.in_keys[0]]
        observation_spec[self.out_keys[0]] = Unbounded(
            shape=(*observation_spec.shape, self.code_size), dtype=source.dtype, device=source.device
        )
        return observation_spec

    def train(self, mode: bool = True) -> GridEncoder:
        """The encoder stays in eval mode: its weights are frozen features, not a learner."""
        super().train(mode)
        self.encoder.eval()
        return self


class EgoPatch(Transform):
    """``grid`` + ``position`` → ``ego_patch`` ``[*B, P, P]``: the cells around the robot,
    cells beyond the border occupied."""

    def __init__(self, patch_size: int, cell_size: float, *, out_key: str = "ego_patch") -> None:
        super().__init__(in_keys=["grid", "position"], out_keys=[out_key])
        self.patch_size, self.cell_size = patch_size, cell_size

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        patch = egocentric_patch(
            next_tensordict.get("grid"), next_tensordict.get("position"), self.patch_size, self.cell_size
        )
        next_tensordict.set(self.out_keys[0], patch)
        return next_tensordict

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        return self._call(tensordict_reset)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Outside an env (a replay buffer, ``aenav.Policy``) the patch is made the same way."""
        return self._call(tensordict)

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        grid = observation_spec["grid"]
        observation_spec[self.out_keys[0]] = Bounded(
            0.0, 1.0, shape=(*observation_spec.shape, self.patch_size, self.patch_size),
            dtype=grid.dtype, device=grid.device,
        )  # fmt: skip
        return observation_spec


def pose_norm(map_size: float) -> ObservationNorm:
    """Position and target from [0, L] to [-1, 1], as new keys (the metres stay for evaluation)."""
    return ObservationNorm(
        loc=-1.0, scale=2.0 / map_size, in_keys=list(POSE_KEYS), out_keys=list(NORMALISED_POSE_KEYS),
        standard_normal=False,
    )  # fmt: skip


def observation_transforms(
    kind: str, *, map_size: float, cell_size: float, encoder: nn.Module | None, code_size: int, patch_size: int = 15
) -> Compose:
    """The chain that builds ``observation`` = [x, y, x_t, y_t, features] for ``ae=kind``."""
    steps: list[Transform] = []
    if kind == "ego":
        steps += [EgoPatch(patch_size, cell_size), GridEncoder(encoder, code_size, in_key="ego_patch")]
    elif kind in ("paper", "none"):
        steps.append(GridEncoder(encoder, code_size))
    else:
        raise ValueError(f"unknown ae kind {kind!r}")
    steps += [
        pose_norm(map_size),
        CatTensors(in_keys=[*NORMALISED_POSE_KEYS, "grid_code"], out_key="observation", del_keys=False, sort=False),
    ]
    return Compose(*steps)
