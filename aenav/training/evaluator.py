"""Periodic deterministic evaluation on a fixed set of held-out episodes."""

from __future__ import annotations

import torch
from torchrl.envs import EnvBase
from torchrl.envs.utils import ExplorationType, set_exploration_type

from aenav.task.outcomes import OUTCOMES, outcome_index, outcome_rates


class Evaluator:
    """Runs the same ``B`` episodes every time: the env is reseeded with ``seed`` before each
    evaluation, and each row's first episode is scored (an episode ends within
    ``max_steps``, so one rollout of ``max_steps`` covers it)."""

    def __init__(self, env: EnvBase, seed: int, max_steps: int) -> None:
        self.env, self.seed, self.max_steps = env, seed, max_steps

    @torch.no_grad()
    def __call__(self, actor) -> dict[str, float]:
        self.env.set_seed(self.seed)
        with set_exploration_type(ExplorationType.DETERMINISTIC):
            data = self.env.rollout(self.max_steps, actor, break_when_any_done=False)
        nxt = data["next"]
        done = nxt["done"][..., 0]  # [B, T]
        first = done.float().argmax(1)
        rows = torch.arange(done.shape[0], device=done.device)
        flags = [nxt[key][rows, first, 0] for key in OUTCOMES]  # the env flags each
        metrics: dict[str, float] = outcome_rates(outcome_index(*flags))
        reward = nxt["reward"][..., 0]
        in_episode = torch.arange(done.shape[1], device=done.device)[None] <= first[:, None]
        metrics["return"] = (reward * in_episode).sum(1).mean().item()
        metrics["episode_length"] = (first + 1).float().mean().item()
        return metrics
