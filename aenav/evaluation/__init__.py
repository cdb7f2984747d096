"""Evaluation: every policy is judged by the same task core."""

from aenav.evaluation.rollout import OUTCOMES, Episodes, rollout

__all__ = ["OUTCOMES", "Episodes", "rollout"]
