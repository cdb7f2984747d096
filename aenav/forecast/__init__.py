"""A learned forecast of where moving obstacles will be: per cell, the probability that an
obstacle occupies it 1 to ``horizon`` steps ahead, from the last ``depth`` grids. Trained by
supervision on the task core's own obstacle dynamics (no robot, no reward), it ranks the
steps that the predictive planner's sound bound cannot tell apart (:mod:`aenav.planners.forecast`)."""

from aenav.forecast.config import ForecastConfig
from aenav.forecast.model import ForecastNet, forecast_inputs, load_forecaster, save_forecaster

__all__ = ["ForecastConfig", "ForecastNet", "forecast_inputs", "load_forecaster", "save_forecaster"]
