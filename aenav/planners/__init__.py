"""Classical baselines, each an object with ``reset(batch_size)`` and
``act(grid, position, target) -> heading`` (the Policy API); ``oracle`` is privileged (marked so in
every table): it is handed the true episode state instead (``act_privileged``)."""

from aenav.planners.apf import PotentialField
from aenav.planners.astar import AStarPlanner
from aenav.planners.oracle import OraclePlanner
from aenav.planners.predictive import BoxedPlanner, PredictivePlanner, RiskAwarePlanner, TrackedPlanner
from aenav.planners.straight import StraightLine

BASELINES = {
    "straight": StraightLine,
    "astar": AStarPlanner,
    "apf": PotentialField,
    "predictive": PredictivePlanner,
    "predictive_risk": RiskAwarePlanner,
    "predictive_tracked": TrackedPlanner,
    "predictive_boxed": BoxedPlanner,
    "oracle": OraclePlanner,
}
PRIVILEGED = frozenset(name for name, planner in BASELINES.items() if getattr(planner, "privileged", False))

__all__ = [
    "BASELINES",
    "PRIVILEGED",
    "AStarPlanner",
    "BoxedPlanner",
    "OraclePlanner",
    "PotentialField",
    "PredictivePlanner",
    "RiskAwarePlanner",
    "StraightLine",
    "TrackedPlanner",
]
