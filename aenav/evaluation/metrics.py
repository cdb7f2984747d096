"""TASK.md's metrics, counted from the step's own events."""

from __future__ import annotations

import time
from collections.abc import Callable

import torch

from aenav.evaluation.rollout import Episodes, decide
from aenav.task import NavConfig, NavTask
from aenav.task.octile import reference_length
from aenav.task.outcomes import outcome_rates


def episode_metrics(episodes: Episodes, config: NavConfig) -> dict:
    """Outcome rates over reachable episodes (unreachable ones, where A* finds no path on the
    start grid, are counted and left out), path-length ratio of successes against the
    octile reference, and steps."""
    reference = reference_length(episodes.grid, episodes.start, episodes.target, config.cell_size)
    reachable = torch.isfinite(reference)
    rates = outcome_rates(episodes.outcome[reachable])
    success = (episodes.outcome == 0) & reachable
    ratio = episodes.steps[success].float() * config.step_size / reference[success]
    return {
        "episodes": len(episodes.outcome),
        "unreachable": int((~reachable).sum()),
        **rates,
        "path_ratio_median": float(ratio.median()) if len(ratio) else None,
        "path_ratio_mean": float(ratio.mean()) if len(ratio) else None,
        "steps_mean": float(episodes.steps[reachable].float().mean()),
    }


BATCH_BUDGET_S = 10.0
"""Seconds of timed batch calls after which :func:`latency` stops (three calls at least)."""


@torch.no_grad()
def timed_calls(policy, task: NavTask, config: NavConfig, batch: int, calls: int, *, warmup: int,
                budget_s: float = float("inf"), on_timed: Callable[[], None] | None = None,
                ) -> torch.Tensor:  # fmt: skip
    """Seconds of each of ``calls`` timed decisions of ``policy`` for ``batch`` robots, after ``warmup``
    untimed ones (``on_timed`` is called once, between the two). On a moving ``config`` the episodes
    advance between calls, untimed, so that a policy that remembers grids sees them change, as a filter
    with memory meets them; robots whose episode ends start another, so they stay on the map. The timed
    calls stop once they add up to ``budget_s`` (three at least)."""
    state = task.reset(batch)
    policy.reset(state.batch_size)
    out = []
    for call in range(warmup + calls):
        if call == warmup and on_timed is not None:
            on_timed()
        start = time.perf_counter()
        heading = decide(policy, state, config)
        if call >= warmup:
            out.append(time.perf_counter() - start)
            if len(out) >= 3 and sum(out) >= budget_s:
                break
        if config.moving:
            state, result = task.step(state, heading)
            state = task.reset_rows(state, result.terminated | result.truncated)
    return torch.tensor(out)


def latency(policy, config: NavConfig, *, calls: int = 200, batch: int = 1024, device="cpu",
            batch_budget_s: float = BATCH_BUDGET_S) -> dict:  # fmt: skip
    """Wall time from observation tensors to heading (:func:`timed_calls`): one robot (p50, p99 in ms)
    and per robot in a batch of ``batch`` (µs, median). The batch's timed calls (``calls // 10``, at
    least three) stop once they add up to ``batch_budget_s``: a planner that needs seconds per batch is
    timed in a minute, not in an hour, and the median of a few multi-second calls is as steady as that
    of many short ones."""
    task = NavTask(config, device=device, seed=0)
    one = timed_calls(policy, task, config, 1, calls, warmup=5)
    # two warm-up calls for the batch (a planner may allocate on its first): fewer than one robot's five,
    # since a batch call may take seconds
    many = timed_calls(policy, task, config, batch, max(calls // 10, 3), warmup=2, budget_s=batch_budget_s)
    return {
        "one_robot_p50_ms": float(one.quantile(0.5) * 1e3),
        "one_robot_p99_ms": float(one.quantile(0.99) * 1e3),
        f"per_robot_at_{batch}_us": float(many.median() / batch * 1e6),
        f"decisions_per_s_at_{batch}": float(batch / many.median()),
    }
