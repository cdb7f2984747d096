"""Episode outcomes, named once: the env's flags, both evaluators and the reports count these.

An episode ends in exactly one of them: the step's terminal event (TASK.md's step order makes
success, collision and out-of-map exclusive) or, with none, the time limit.
"""

from __future__ import annotations

import torch

OUTCOMES = ("success", "collision", "out_of_map", "truncated")
EVENTS = OUTCOMES[:3]
"""The terminal events, flagged per step beside ``terminated`` / ``truncated``."""


def outcome_index(success: torch.Tensor, collision: torch.Tensor, out_of_map: torch.Tensor,
                  truncated: torch.Tensor) -> torch.Tensor:  # fmt: skip
    """``[...]`` int64 index into :data:`OUTCOMES` of the step's outcome; -1 where the episode goes on."""
    events = torch.stack((success, collision, out_of_map, truncated), -1)
    return torch.where(events.any(-1), events.float().argmax(-1), -1)


def outcome_rates(outcome: torch.Tensor) -> dict[str, float]:
    """The share of episodes that ended in each outcome (``outcome``: indices into :data:`OUTCOMES`)."""
    if (outcome < 0).any():
        raise ValueError("every episode must have ended (an outcome index of -1 means it still runs)")
    counts = torch.bincount(outcome.reshape(-1).cpu(), minlength=len(OUTCOMES)).double()
    total = max(outcome.numel(), 1)
    return {name: float(count) / total for name, count in zip(OUTCOMES, counts, strict=True)}
