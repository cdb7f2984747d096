"""Roll a policy out on the task core and count outcomes by the step's own events."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Protocol

import torch

from aenav.task import NavConfig, NavState, NavTask
from aenav.task.outcomes import outcome_index, outcome_rates


class HeadingPolicy(Protocol):
    def reset(self, batch_size: int | None = None) -> None: ...
    def act(self, grid: torch.Tensor, position: torch.Tensor, target: torch.Tensor) -> torch.Tensor: ...


class PrivilegedPolicy(Protocol):
    """A planner that is handed the true episode state (obstacle centres and velocities), not just
    the observation: an upper bound for evaluation, never a policy to deploy. It says so with
    ``privileged = True``; only :func:`decide` hands it the state."""

    privileged: bool

    def reset(self, batch_size: int | None = None) -> None: ...
    def act_privileged(self, state: NavState, config: NavConfig) -> torch.Tensor: ...


def is_privileged(policy: object) -> bool:
    return getattr(policy, "privileged", False) is True


def act_with_state(policy: PrivilegedPolicy, state: NavState, config: NavConfig) -> torch.Tensor:
    """The privileged hook: headings from the true state. Refused for every other policy, so that
    no ordinary policy (``aenav.Policy``, the baselines) can be given more than it observes."""
    if not is_privileged(policy):
        raise TypeError(
            f"{type(policy).__name__} is not a privileged planner: it acts on the observation "
            "(grid, position, target) alone and is never handed the episode state"
        )
    return policy.act_privileged(state, config)


def decide(policy: HeadingPolicy | PrivilegedPolicy, state: NavState, config: NavConfig) -> torch.Tensor:
    """A policy's headings for ``state``: the observation for ordinary policies, the state for
    privileged ones (the one place where evaluation tells the two apart)."""
    if is_privileged(policy):
        return act_with_state(policy, state, config)
    return policy.act(state.grid, state.position, state.target)


@dataclass
class Episodes:
    """B finished episodes. Paths are frozen after each episode's last step."""

    grid: torch.Tensor  # [B, N, N] the grid at reset
    end_grid: torch.Tensor  # [B, N, N] the grid at each episode's last step
    start: torch.Tensor  # [B, 2]
    target: torch.Tensor  # [B, 2]
    path: torch.Tensor  # [T + 1, B, 2] positions, index 0 = start
    outcome: torch.Tensor  # [B] int64 index into aenav.task.outcomes.OUTCOMES
    steps: torch.Tensor  # [B] int64 steps taken
    returns: torch.Tensor  # [B] float sum of rewards
    obstacles: torch.Tensor | None  # [T + 1, B, K, 2] obstacle centres on moving maps
    active: torch.Tensor | None  # [B, K]

    def rates(self) -> dict[str, float]:
        return outcome_rates(self.outcome)


@torch.no_grad()
def rollout(
    task: NavTask,
    policy: HeadingPolicy | PrivilegedPolicy,
    batch_size: int | None = None,
    *,
    state: NavState | None = None,
    record_obstacles: bool = True,
) -> Episodes:
    """Run ``batch_size`` fresh episodes (or the episodes of a given ``state``) to their end,
    all robots stepped together (``record_obstacles`` keeps the obstacles' tracks on moving
    maps, for pictures)."""
    if state is None:
        state = task.reset(batch_size)
    batch_size = state.batch_size
    policy.reset(batch_size)
    # A policy with ``keep(mask)`` follows only the robots still running: it is asked for their
    # headings alone and told to forget the others (finished robots step on with heading 0, their
    # episode already over). Per-robot policies decide the same either way; it saves the work of
    # planning for finished robots. Policies without it see the whole batch every step.
    keep = getattr(policy, "keep", None)
    following = torch.arange(batch_size, device=task.device)
    start_grid = end_grid = state.grid
    path = [state.position]
    tracks = [state.obstacles] if task.config.moving and record_obstacles else None
    alive = torch.ones(batch_size, dtype=torch.bool, device=task.device)
    outcome = torch.full((batch_size,), -1, dtype=torch.long, device=task.device)
    returns = torch.zeros(batch_size, device=task.device)
    steps = torch.zeros(batch_size, dtype=torch.long, device=task.device)
    for _ in range(task.config.max_steps):
        if callable(keep):
            heading = torch.zeros(batch_size, device=task.device)
            heading[following] = decide(policy, state.rows(following), task.config).to(heading)
        else:  # finished robots that left the map are shown inside it (their heading is ignored)
            heading = decide(policy, replace(state, position=state.position.clamp(0.0, task.config.map_size)),
                             task.config)  # fmt: skip
        state, result = task.step(state, heading)
        now = outcome_index(result.success, result.collision, result.out_of_map, result.truncated)
        ended = alive & (now >= 0)
        outcome = torch.where(ended, now, outcome)
        end_grid = torch.where(alive[:, None, None], state.grid, end_grid)
        returns = returns + torch.where(alive, result.reward, 0.0)
        steps = steps + alive.long()
        path.append(torch.where(alive[:, None], state.position, path[-1]))
        if tracks is not None:
            tracks.append(state.obstacles)
        alive = alive & ~ended
        if not alive.any():
            break
        if callable(keep) and ended.any():
            keep(alive[following])
            following = alive.nonzero().squeeze(1)
    return Episodes(
        grid=start_grid,
        end_grid=end_grid,
        start=path[0],
        target=state.target,
        path=torch.stack(path),
        outcome=outcome,
        steps=steps,
        returns=returns,
        obstacles=torch.stack(tracks) if tracks is not None else None,
        active=state.active if tracks is not None else None,
    )
