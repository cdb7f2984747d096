"""The ``env`` config group's schema for training: the task (TASK.md's :class:`NavConfig`) and the
interface the agent learns through, its action parameterisation and its training reward."""

from __future__ import annotations

from dataclasses import dataclass, fields

from aenav.envs.action import ACTIONS
from aenav.envs.reward import REWARDS
from aenav.task import NavConfig
from aenav.task.route import ROUTE_CLEARANCE


@dataclass
class EnvConfig(NavConfig):
    """:class:`NavConfig` plus how the agent acts and is rewarded (both shape what it learns, not the task)."""

    action: str = "heading"
    """``heading``: the paper's φ = π·tanh(·). ``vector``: a 2-D output whose ``atan2`` is φ
    (no seam at ±π). ``goal_frame``: the same vector, read relative to the goal's direction.
    ``route_frame``: relative to the direction of the shortest route's next waypoint (needs
    ``obs.field=true``). ``predictive_frame``: relative to the ``predictive`` planner's heading
    (needs ``obs.predictive=true``)."""
    reward: str = "task"
    """``task``: TASK.md's reward. ``progress``: (d_prev − d_new)/d0 ± ``reward_terminal``.
    ``route_progress``: the same with d along the shortest route (needs ``obs.field=true``)."""
    reward_terminal: float = 10.0
    reward_failure: float | None = None
    """What a collision or leaving the map costs in the progress rewards (``None``: ``reward_terminal``,
    as much as the goal earns); larger, and the critic weighs every risk of a collision more."""
    step_cost: float = 0.0
    """Subtracted from the progress reward every step."""
    route_clearance: float = ROUTE_CLEARANCE
    """Cells of clearance kept by the route's waypoint that ``route_frame`` and ``obs.route`` read
    (:data:`aenav.task.route.ROUTE_CLEARANCE`; 0 is replanning A*'s waypoint, which grazes corners)."""
    shield: bool = False
    """Train with the safety shield in the loop: every step takes the shield's heading
    (:class:`aenav.envs.shielded.ShieldedNavEnv`); training logs how often it intervenes."""
    shield_penalty: float = 0.0
    """Subtracted from the training reward on each step the shield turned (needs ``shield``)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        for key, allowed in (("action", ACTIONS), ("reward", REWARDS)):
            if getattr(self, key) not in allowed:
                raise ValueError(f"env.{key} must be one of {allowed}, got {getattr(self, key)!r}")
        if self.shield_penalty < 0 or (self.shield_penalty and not self.shield):
            raise ValueError(f"env.shield_penalty must be ≥ 0 and needs env.shield=true, got {self.shield_penalty}"
                             f" with env.shield={self.shield}")  # fmt: skip
        if not 0 <= self.route_clearance < 1:
            raise ValueError(f"env.route_clearance must be in [0, 1) cells, got {self.route_clearance}")
        if self.step_cost < 0 or self.reward_terminal < 0:
            raise ValueError(
                f"env.step_cost and env.reward_terminal must be ≥ 0, got {self.step_cost}, {self.reward_terminal}"
            )
        if self.reward_failure is not None and (self.reward_failure < 0 or self.reward == "task"):
            raise ValueError(f"env.reward_failure must be ≥ 0 and needs a progress reward (env.reward=progress or "
                             f"route_progress), got {self.reward_failure} with env.reward={self.reward}")  # fmt: skip

    @property
    def task(self) -> NavConfig:
        """The task alone (what ``NavTask``, the planners and saved policies take)."""
        return NavConfig(**{f.name: getattr(self, f.name) for f in fields(NavConfig)})

    def learning(self) -> dict:
        """The keyword arguments of :func:`aenav.envs.factory.make_env` that these fields set."""
        keys = (*LEARNING_FIELDS, "reward_failure", "route_clearance", "shield", "shield_penalty")
        return {key: getattr(self, key) for key in keys}


LEARNING_FIELDS = ("action", "reward", "reward_terminal", "step_cost")
"""The fields that moved from ``agent`` to ``env`` (older saved configs carry them under ``agent``)."""


def migrate_learning(config: dict) -> dict:
    """A saved run config from before the move, with ``agent.{action, reward, ...}`` under ``env``."""
    agent, env = config.get("agent", {}), config.setdefault("env", {})
    for key in LEARNING_FIELDS:
        if key in agent:
            env.setdefault(key, agent.pop(key))
    return config


FIELD_READERS = (("action", "route_frame"), ("reward", "route_progress"))
"""The env settings that read the goal's distance field (``obs.field=true`` computes it)."""


def check_field_readers(action: str, reward: str, obs) -> None:
    """A clear error, naming the key, where ``env.action`` or ``env.reward`` reads what ``obs`` lacks:
    the goal's distance field (``obs.field``) or the predictive planner's heading (``obs.predictive``)."""
    for key, value in (("action", action), ("reward", reward)):
        if (key, value) in FIELD_READERS and not obs.field:
            raise ValueError(f"env.{key}={value} reads the goal's distance field: it needs obs.field=true")
    if action == "predictive_frame" and not obs.predictive:
        raise ValueError(
            "env.action=predictive_frame reads the predictive planner's heading: it needs obs.predictive=true"
        )
