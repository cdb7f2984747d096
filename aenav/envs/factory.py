"""Build the agent's env: ``NavEnv`` + the observation transforms of an ``obs`` config (and the
autoencoder it reads), and (for an agent) its action parameterisation and training reward."""

from __future__ import annotations

import torch
from torchrl.envs import Compose, ExcludeTransform, RewardSum, StepCounter, TransformedEnv

from aenav.encoders.checkpoint import AECheckpoint
from aenav.encoders.config import AEConfig, ObsConfig
from aenav.encoders.transforms import (
    INTERMEDIATE_KEYS,
    ObservationLayout,
    bound_width,
    observation_layout,
    observation_transforms,
)
from aenav.envs.action import ACTIONS, HeadingFromVector
from aenav.envs.config import check_field_readers
from aenav.envs.nav_env import NavEnv
from aenav.envs.reward import REWARDS, ProgressReward, RouteProgressReward, ShieldPenalty
from aenav.envs.shielded import ShieldedNavEnv
from aenav.task import NavConfig
from aenav.task.route import ROUTE_CLEARANCE


def feature_transforms(
    nav: NavConfig, obs: ObsConfig, checkpoint: AECheckpoint | None, route_clearance: float = ROUTE_CLEARANCE
) -> Compose:
    """``observation`` = [pose features, grid features] as ``obs`` says (``checkpoint``: the
    autoencoder that ``obs=paper|ego`` reads, checked against ``nav``; ``None`` for the raw kinds;
    ``route_clearance``: that of the route ``obs.route`` shows)."""
    if obs.encoded:
        if checkpoint is None:
            raise ValueError(f"obs={obs.kind} needs a trained autoencoder checkpoint (ae={obs.kind})")
        checkpoint.check_input(nav.grid_size, obs.kind, obs.patch_size)
        encoder, code_size = checkpoint.model.encoder, checkpoint.model.code_size
    else:
        encoder, code_size = None, raw_width(nav, obs)
    return observation_transforms(
        obs.kind, map_size=nav.map_size, cell_size=nav.cell_size, encoder=encoder, code_size=code_size,
        patch_size=obs.patch_size, pose=obs.pose, history=obs.history, visits=obs.visits, field=obs.field,
        route=obs.route, route_clearance=route_clearance, grid_size=nav.grid_size, predictive=obs.predictive,
        step_size=nav.step_size, bounds=obs.bounds, predictive_risk=obs.predictive_risk,
        predictive_depth=obs.predictive_depth,
    )  # fmt: skip


def raw_width(nav: NavConfig, obs: ObsConfig) -> int:
    """Cells in one frame of the grid as ``obs`` sees it: the patch, or the whole grid."""
    return obs.patch_size**2 if obs.egocentric else nav.grid_size**2


def feature_layout(nav: NavConfig, obs: ObsConfig, ae: AEConfig) -> ObservationLayout:
    """How the ``observation`` of :func:`feature_transforms` is laid out (for compact replay storage)."""
    code_size = ae.code_size if obs.encoded else raw_width(nav, obs)
    bound_cells = bound_width(nav.step_size, nav.cell_size) if obs.bounds else 0
    return observation_layout(obs.kind, code_size=code_size, patch_size=obs.patch_size, pose=obs.pose,
                              history=obs.history, visits=obs.visits, field=obs.field, route=obs.route,
                              predictive=obs.predictive, bound_cells=bound_cells)  # fmt: skip


def make_env(
    nav: NavConfig,
    obs: ObsConfig,
    checkpoint: AECheckpoint | None,
    *,
    batch_size: int,
    device: str | torch.device = "cpu",
    seed: int | None = None,
    maps=None,
    for_agent: bool = False,
    action: str = "heading",
    reward: str = "task",
    reward_terminal: float = 10.0,
    reward_failure: float | None = None,
    step_cost: float = 0.0,
    route_clearance: float = ROUTE_CLEARANCE,
    shield: bool = False,
    shield_penalty: float = 0.0,
) -> TransformedEnv:
    """The task's env with ``observation`` as ``obs`` says.

    ``for_agent`` adds episode counters (``step_count``, ``episode_reward``) and drops the
    intermediate keys (patches, codes and, unless a transform needs the previous step's, the
    grid) once they are in ``observation``, so collectors do not carry 1600 floats per frame
    twice. ``action="vector"`` exposes a 2-D action turned into a heading by ``atan2``
    (``"goal_frame"``: the vector is read in the frame that points at the goal; ``"route_frame"``:
    at the next waypoint of the shortest route, which needs ``obs.field``; ``"predictive_frame"``: along
    the ``predictive`` planner's heading, which needs ``obs.predictive``);
    ``reward="progress"`` trains on :class:`~aenav.envs.reward.ProgressReward`. ``shield`` steps
    with the safety shield in the loop (:class:`~aenav.envs.shielded.ShieldedNavEnv`), each step it
    turns costing ``shield_penalty`` of training reward.
    """
    if action not in ACTIONS:
        raise ValueError(f"action must be one of {ACTIONS}, got {action!r}")
    if reward not in REWARDS:
        raise ValueError(f"reward must be one of {REWARDS}, got {reward!r}")
    if shield_penalty and not shield:
        raise ValueError(f"shield_penalty={shield_penalty} needs shield=true")
    check_field_readers(action, reward, obs)
    env_class = ShieldedNavEnv if shield else NavEnv
    base = env_class(getattr(nav, "task", nav), batch_size=batch_size, device=device, seed=seed, maps=maps)
    transforms = feature_transforms(nav, obs, checkpoint, route_clearance)
    if action != "heading":
        transforms.append(HeadingFromVector(action, cell_size=nav.map_size / nav.grid_size, clearance=route_clearance))
    if reward == "progress":
        transforms.append(ProgressReward(nav.step_size, reward_terminal, step_cost, failure=reward_failure))
    elif reward == "route_progress":
        transforms.append(RouteProgressReward(nav.step_size, reward_terminal, step_cost, nav.map_size / nav.grid_size,
                                              failure=reward_failure))  # fmt: skip
    if shield_penalty:
        transforms.append(ShieldPenalty(shield_penalty))
    env = TransformedEnv(base, transforms)
    if for_agent:
        env.append_transform(StepCounter())
        env.append_transform(RewardSum())
        written = env.observation_spec.keys()
        dropped = [key for key in (*INTERMEDIATE_KEYS, *(["grid"] if obs.history == 1 else [])) if key in written]
        env.append_transform(ExcludeTransform(*dropped))
    return env.to(device)
