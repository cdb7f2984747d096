"""The navigation task of TASK.md: the rules, once, as batched torch code."""

from aenav.task.collision import segment_hits_grid
from aenav.task.config import NavConfig
from aenav.task.core import NavState, NavTask, StepResult, wrap_angle
from aenav.task.maps import load_map, place_centered, validate_grid

__all__ = [
    "NavConfig",
    "NavState",
    "NavTask",
    "StepResult",
    "load_map",
    "place_centered",
    "segment_hits_grid",
    "validate_grid",
    "wrap_angle",
]
