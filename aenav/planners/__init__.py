"""Classical baselines, each an object with ``reset(batch_size)`` and
``act(grid, position, target) -> heading`` (the Policy API)."""

from aenav.planners.apf import PotentialField
from aenav.planners.astar import AStarPlanner
from aenav.planners.straight import StraightLine

BASELINES = {"straight": StraightLine, "astar": AStarPlanner, "apf": PotentialField}

__all__ = ["BASELINES", "AStarPlanner", "PotentialField", "StraightLine"]
