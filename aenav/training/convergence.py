"""The convergence rule of Table 1, made explicit (see ``ConvergenceConfig``)."""

from __future__ import annotations

from dataclasses import dataclass, field

from aenav.training.config import ConvergenceConfig


@dataclass
class ConvergenceTracker:
    rule: ConvergenceConfig
    streak: list[dict] = field(default_factory=list)
    converged: dict | None = None

    def update(self, success: float, **at) -> bool:
        """Record one evaluation (``at``: frames, episodes, seconds …); True once converged."""
        if self.converged is not None:
            return True
        if success >= self.rule.success:
            self.streak.append({"success": success, **at})
            if len(self.streak) >= self.rule.hold:
                self.converged = self.streak[0]
        else:
            self.streak.clear()
        return self.converged is not None

    def summary(self) -> dict:
        rule = f"success ≥ {self.rule.success:g} for {self.rule.hold} evaluations in a row"
        if self.converged is None:
            return {"converged": False, "rule": rule}
        return {"converged": True, "rule": rule, **self.converged}
