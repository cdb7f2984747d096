"""Evaluation: every policy is judged by the same task core."""

from aenav.evaluation.rollout import Episodes, rollout
from aenav.task.outcomes import OUTCOMES

__all__ = ["OUTCOMES", "Episodes", "rollout"]
