"""The ``agent`` config group's schema. Defaults are the paper's Tables 4–6."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import List, Optional  # noqa: UP035 - OmegaConf needs typing generics

ACTIVATIONS = ("tanh", "relu", "elu")
AGENTS = ("ddpg", "td3")


@dataclass
class AgentConfig:
    name: str = "ddpg"
    actor_hidden: List[int] = field(default_factory=lambda: [1024, 256])  # noqa: UP006 - Table 5
    actor_activation: str = "tanh"
    actor_start: Optional[List[float]] = None  # noqa: UP006
    """The action the untrained actor outputs for every observation (inside the action's bounds),
    or ``None`` for the usual random start. ``[0.8, 0.0]`` with ``env.action=route_frame`` starts
    the policy on the shortest route, so exploration begins from A* rather than from a random turn."""
    prior_weight: float = 0.0
    """TD3: weight of ‖π(s) − ``actor_start``‖² in the actor loss, beside −Q scaled to unit mean
    magnitude (TD3+BC's form); 0 keeps TD3's own actor loss."""
    critic_hidden: List[int] = field(default_factory=lambda: [256])  # noqa: UP006 - Table 4
    critic_activation: str = "relu"
    gamma: float = 0.9
    tau: float = 0.001
    target_update_every: int = 1
    """C of Table 6: soft-update the targets after every C-th gradient update."""
    actor_lr: float = 1e-4
    critic_lr: float = 1e-3
    buffer_size: int = 10_000
    batch_size: int = 128
    init_random_frames: int = 500
    """P of Table 6: frames of uniformly random headings before the policy acts."""
    noise_std: float = 0.5
    noise_decay: float = 0.995
    """Exploration std = noise_std · noise_decay^n, n = finished training episodes (our
    reading of Table 6's "num of training"); 1.0 keeps it constant."""
    policy_noise: float = 0.2
    """TD3: std of the target-policy smoothing noise (on the action's scale)."""
    noise_clip: float = 0.5
    policy_delay: int = 2
    """TD3: the actor and the targets are updated every ``policy_delay``-th critic update."""

    def __post_init__(self) -> None:
        if self.name not in AGENTS:
            raise ValueError(f"agent.name must be one of {AGENTS}, got {self.name!r}")
        for key in ("actor_activation", "critic_activation"):
            if getattr(self, key) not in ACTIVATIONS:
                raise ValueError(f"agent.{key} must be one of {ACTIVATIONS}, got {getattr(self, key)!r}")
        for key in ("buffer_size", "batch_size", "target_update_every", "policy_delay"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"agent.{key} must be a positive integer, got {value!r}")
        if self.init_random_frames < 0:
            raise ValueError(f"agent.init_random_frames must be ≥ 0, got {self.init_random_frames}")
        for key in ("actor_lr", "critic_lr"):
            if not getattr(self, key) > 0:
                raise ValueError(f"agent.{key} must be > 0, got {getattr(self, key)}")
        if not 0 <= self.gamma <= 1:
            raise ValueError(f"agent.gamma must be in [0, 1], got {self.gamma}")
        if not 0 < self.tau <= 1:
            raise ValueError(f"agent.tau must be in (0, 1], got {self.tau}")
        if self.prior_weight < 0 or (self.prior_weight and self.name != "td3"):
            raise ValueError(f"agent.prior_weight must be ≥ 0 and needs agent.name=td3, got {self.prior_weight} "
                             f"with agent.name={self.name}")  # fmt: skip
        if self.policy_noise < 0 or self.noise_clip < 0:
            raise ValueError(
                f"agent.policy_noise and agent.noise_clip must be ≥ 0, got {self.policy_noise}, {self.noise_clip}"
            )
        if self.noise_std < 0 or not 0 < self.noise_decay <= 1:
            raise ValueError(
                f"agent.noise_std must be ≥ 0 and agent.noise_decay in (0, 1], got {self.noise_std}, {self.noise_decay}"
            )
