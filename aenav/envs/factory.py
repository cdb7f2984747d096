"""Build the agent's env: ``NavEnv`` + the observation transforms of an ``ae`` config."""

from __future__ import annotations

import torch
from torchrl.envs import ExcludeTransform, RewardSum, StepCounter, TransformedEnv

from aenav.encoders.checkpoint import AECheckpoint
from aenav.encoders.config import AEConfig
from aenav.encoders.transforms import observation_transforms
from aenav.envs.nav_env import NavEnv
from aenav.task import NavConfig


def make_env(
    nav: NavConfig,
    ae: AEConfig,
    checkpoint: AECheckpoint | None,
    *,
    batch_size: int,
    device: str | torch.device = "cpu",
    seed: int | None = None,
    maps=None,
    for_agent: bool = False,
) -> TransformedEnv:
    """``observation`` = [x, y, x_t, y_t, features] with features from ``ae.kind``.

    ``checkpoint`` is the trained autoencoder (``None`` only for ``ae=none``); it is
    checked against the env's grid size and patch size before use. ``for_agent`` adds
    episode counters (``step_count``, ``episode_reward``) and drops the grid, the patch
    and the code once they are in ``observation``, so collectors and replay buffers do
    not carry 1600 floats per frame twice.
    """
    if ae.kind == "none":
        encoder, code_size = None, nav.grid_size**2
    else:
        if checkpoint is None:
            raise ValueError(f"ae={ae.kind} needs a trained autoencoder checkpoint")
        checkpoint.check_compatible(nav.grid_size, ae)
        encoder, code_size = checkpoint.model.encoder, checkpoint.model.code_size
    base = NavEnv(nav, batch_size=batch_size, device=device, seed=seed, maps=maps)
    transforms = observation_transforms(
        ae.kind, map_size=nav.map_size, cell_size=nav.cell_size, encoder=encoder, code_size=code_size,
        patch_size=ae.patch_size,
    )  # fmt: skip
    if for_agent:
        transforms.append(StepCounter())
        transforms.append(RewardSum())
        transforms.append(ExcludeTransform("grid", "grid_code", *(["ego_patch"] if ae.kind == "ego" else [])))
    return TransformedEnv(base, transforms).to(device)
