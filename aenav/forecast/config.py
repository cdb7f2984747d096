"""The schema of the ``forecast`` group: the forecaster's network and its supervised training."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import List  # noqa: UP035 - OmegaConf needs typing generics

from aenav.task.config import check_int, check_real
from aenav.task.generators import MAP_KINDS


@dataclass
class ForecastConfig:
    depth: int = 8
    """Grids it sees, the newest last (the tracked planner's history)."""
    horizon: int = 3
    """Steps ahead it forecasts, one output channel each (the predictive search's horizon)."""
    channels: int = 32
    dilations: List[int] = field(default_factory=lambda: [1, 2, 4, 8])  # noqa: UP006
    """One 3×3 convolution each: the receptive field's radius is their sum (15 cells: an obstacle
    at 1 m/s crosses 7 cells in 8 grids and 3 more ahead)."""
    velocity_bank: int = 0
    """Candidate velocities per axis (evenly over [-1, 1] cells per step) whose motion evidence the
    network also sees (:meth:`~aenav.forecast.model.ForecastNet.motion_evidence`); 0: none, the
    frames alone."""
    grid_size: int = 40
    map_kind: str = "scatter"
    """The maps its obstacles move on (walls stay where they are)."""
    v_max_low: float = 0.25
    v_max_high: float = 1.0
    """Each batch of sequences draws v_max uniformly from [low, high]; obstacle speeds are uniform in [0, v_max]."""
    speed_mix: int = 1
    """v_max draws per batch of sequences, each moving an equal share of them (1: the whole batch at one
    speed, so the network's last updates see one speed only, which it then favours)."""
    sequences: int = 64
    sequence_steps: int = 60
    refresh_every: int = 100
    """Updates between new batches of sequences (fresh episodes: no data is seen twice for long)."""
    updates: int = 6000
    batch_size: int = 32
    lr: float = 1e-3
    lr_final: float = 3e-4
    """The learning rate of the last 30 % of the updates."""
    seed: int = 0
    eval_sequences: int = 64
    eval_seed: int = 1_000_003
    """Held-out sequences for the reported loss: an env seed no training batch uses (checked)."""
    threads: int = 1

    def __post_init__(self) -> None:
        for name in ("depth", "horizon", "channels", "grid_size", "sequences", "refresh_every", "updates",
                     "batch_size", "eval_sequences", "threads", "speed_mix"):  # fmt: skip
            check_int(f"forecast.{name}", getattr(self, name), minimum=1)
        check_int("forecast.sequence_steps", self.sequence_steps, minimum=self.horizon + 1)
        check_int("forecast.velocity_bank", self.velocity_bank, minimum=0)
        if self.velocity_bank == 1:
            raise ValueError("forecast.velocity_bank must be 0 (none) or at least 2 velocities per axis, got 1")
        if not self.dilations:
            raise ValueError("forecast.dilations must list at least one dilation")
        for d in self.dilations:
            check_int("forecast.dilations[]", d, minimum=1)
        for name in ("lr", "lr_final"):
            check_real(f"forecast.{name}", getattr(self, name), positive=True)
        check_real("forecast.v_max_low", self.v_max_low, positive=False)
        check_real("forecast.v_max_high", self.v_max_high, positive=True)
        if self.v_max_low > self.v_max_high:
            raise ValueError(
                f"forecast.v_max_low ({self.v_max_low}) must not exceed forecast.v_max_high ({self.v_max_high})"
            )
        if self.speed_mix > self.sequences:
            raise ValueError(
                f"forecast.speed_mix ({self.speed_mix}) must not exceed forecast.sequences ({self.sequences})"
            )
        self._check_seeds()
        if self.map_kind not in MAP_KINDS:
            raise ValueError(f"forecast.map_kind must be one of {', '.join(MAP_KINDS)}, got {self.map_kind!r}")

    def _check_seeds(self) -> None:
        """Keep every training batch's env seed its own and apart from the held-out one
        (:func:`~aenav.forecast.training.training_seed` packs seed, refresh and share into one int)."""
        check_int("forecast.seed", self.seed, minimum=0)
        check_int("forecast.eval_seed", self.eval_seed, minimum=0)
        if self.seed >= 2**20:
            raise ValueError(f"forecast.seed must be below 2**20 (1048576), got {self.seed}")
        if self.speed_mix > 1024:
            raise ValueError(f"forecast.speed_mix must be at most 1024, got {self.speed_mix}")
        refreshes = -(-self.updates // self.refresh_every)
        if refreshes > 2**32:
            raise ValueError(f"forecast.updates / forecast.refresh_every must be at most 2**32, got {refreshes}")
        first = self.seed << 32
        if first <= self.eval_seed < first + refreshes or self.eval_seed >= 2**62:
            raise ValueError(
                f"forecast.eval_seed ({self.eval_seed}) is a training batch's env seed for forecast.seed={self.seed}: "
                "choose one below 2**62 outside [seed·2**32, seed·2**32 + batches)"
            )
