"""The task's parameters: every number of TASK.md, with TASK.md's defaults.

One dataclass serves Python callers and Hydra (it is the schema of the ``env``
config group), so a misspelt key or a wrong type fails when the config is
composed, and an impossible value fails here, at construction, naming the field.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any, Optional

from aenav.task.generators import MAP_KINDS


@dataclass
class NavConfig:
    """Parameters of the navigation task (TASK.md, version 1)."""

    grid_size: int = 40
    """N: the map is rasterised to an N×N occupancy grid."""
    map_size: float = 4.0
    """L: the map is the square [0, L]² in metres."""
    step_size: float = 0.1
    """d0: the robot moves this far along its heading each step (metres)."""
    goal_radius: float = 0.1
    """The goal is reached when the robot ends a step within this distance of the target."""
    max_steps: int = 200
    """Episodes are truncated (not terminated) after this many steps."""
    min_obstacles: Optional[int] = None
    """Smallest obstacle count K of a random map; ``None`` means min(1, k_max)."""
    max_obstacles: Optional[int] = None
    """Largest obstacle count K_max; ``None`` means ⌊N²/16⌋ − 1 (99 at N = 40, 24 at 20, 5 at 10)."""
    map_kind: str = "scatter"
    """Which generator draws a random map's walls, on which the K obstacle cells are then scattered
    (:mod:`aenav.task.generators`): ``scatter`` (no walls: the paper's maps, TASK.md's), ``clusters``,
    ``walls``, ``rooms``, ``mazes`` or ``mixed``. Walls stay where they are on moving maps; the
    obstacles move over them. On every map but ``scatter`` the target is reachable from the start."""
    moving: bool = False
    """Obstacles move with a random constant velocity and reflect off the border."""
    v_max: float = 1.0
    """Largest obstacle speed (m/s); each obstacle's speed is uniform in [0, v_max]."""
    still_fraction: float = 0.0
    """On moving maps, the share of episodes whose obstacles stand still (a training mix, so that one
    planner learns static and moving scenes; TASK.md's suites use 0)."""
    dt: float = 0.1
    """Time per step (s); obstacles move v·dt per step."""
    min_start_target_distance: float = 1.0
    """Start and target are sampled at least this far apart (metres)."""
    reward_goal: float = 100.0
    reward_collision: float = -100.0
    reward_out_of_map: float = -100.0
    contact_tolerance: float = 1e-6
    """Squares are closed and inflated by this much (metres) so that float32 rounding of
    positions cannot turn a touch into a miss; far below the "under a millimetre" clips
    that must collide."""

    def __post_init__(self) -> None:
        check_int("grid_size", self.grid_size, minimum=1)
        if self.map_kind not in MAP_KINDS:
            raise ValueError(f"map_kind must be one of {', '.join(MAP_KINDS)}, got {self.map_kind!r}")
        check_int("max_steps", self.max_steps, minimum=1)
        for name in ("map_size", "step_size", "goal_radius", "dt"):
            check_real(name, getattr(self, name), positive=True)
        for name in ("v_max", "min_start_target_distance", "contact_tolerance"):
            check_real(name, getattr(self, name), positive=False)
        for name in ("reward_goal", "reward_collision", "reward_out_of_map"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"{name} must be a finite number, got {value!r}")
        check_real("still_fraction", self.still_fraction, positive=False)
        if self.still_fraction > 1 or (self.still_fraction and not self.moving):
            raise ValueError(f"still_fraction must be in [0, 1] and needs moving=true, got {self.still_fraction}"
                             f" with moving={self.moving}")  # fmt: skip
        cells = self.grid_size**2
        if self.max_obstacles is not None:
            check_int("max_obstacles", self.max_obstacles, minimum=0)
            if self.max_obstacles >= cells - 1:
                raise ValueError(
                    f"max_obstacles={self.max_obstacles} leaves fewer than 2 free cells on a "
                    f"{self.grid_size}×{self.grid_size} grid (need max_obstacles ≤ {cells - 2})"
                )
        if self.min_obstacles is not None:
            check_int("min_obstacles", self.min_obstacles, minimum=0)
            if self.min_obstacles > self.k_max:
                raise ValueError(f"min_obstacles={self.min_obstacles} is larger than max_obstacles={self.k_max}")
        if self.v_max * self.dt >= self.map_size:
            raise ValueError(
                f"v_max={self.v_max} moves an obstacle v_max·dt={self.v_max * self.dt} m per step, "
                f"not less than map_size={self.map_size}"
            )
        if self.step_size >= self.map_size:
            raise ValueError(f"step_size={self.step_size} must be smaller than map_size={self.map_size}")
        diagonal = math.sqrt(2.0) * self.map_size
        if self.min_start_target_distance >= diagonal:
            raise ValueError(
                f"min_start_target_distance={self.min_start_target_distance} cannot be met "
                f"on a {self.map_size} m map (diagonal {diagonal:.3f} m)"
            )

    @property
    def k_max(self) -> int:
        """The largest obstacle count: ``max_obstacles`` or TASK.md's ⌊N²/16⌋ − 1."""
        if self.max_obstacles is not None:
            return self.max_obstacles
        return max(self.grid_size**2 // 16 - 1, 0)

    @property
    def k_min(self) -> int:
        """The smallest obstacle count: ``min_obstacles`` or min(1, k_max)."""
        return self.min_obstacles if self.min_obstacles is not None else min(1, self.k_max)

    @property
    def cell_size(self) -> float:
        return self.map_size / self.grid_size

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def check_int(name: str, value: Any, *, minimum: int) -> None:
    """An integer ``value`` ≥ ``minimum`` (not a bool), else a ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ValueError(f"{name} must be an integer ≥ {minimum}, got {value!r}")


def check_bool(name: str, value: Any) -> None:
    """``value`` True or False, else a ValueError naming ``name``."""
    if not isinstance(value, bool):
        raise ValueError(f"{name} must be true or false, got {value!r}")


def check_real(name: str, value: Any, *, positive: bool) -> None:
    """A finite real ``value`` > 0 (``positive``) or ≥ 0, else a ValueError naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    if positive and value <= 0:
        raise ValueError(f"{name} must be a finite number > 0, got {value}")
    if not positive and value < 0:
        raise ValueError(f"{name} must be a finite number ≥ 0, got {value}")
