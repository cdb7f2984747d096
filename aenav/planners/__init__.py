"""Classical baselines, each an object with ``reset(batch_size)`` and
``act(grid, position, target) -> heading``."""

from aenav.planners.straight import StraightLine

__all__ = ["StraightLine"]
