"""A lever on the help itself (issue 15): which obstacles the tracked bound follows. The longer
history's bound (:mod:`aenav.shield.tracked`) tracks the obstacles near each robot, as near as the
call needs: at 40×40 the shield's check (two steps) tracks those within 6 cells, the planner's search
(three) those within 9 (``reach_in_cells(3)`` is 5: 3 · 0.1 / 0.1 rounds up past 3). With ``carry``
that is not the same bound: an obstacle that has come in from 9 cells carries its hull from further
back, so the planner's bound is narrower, and the shield (``SafetyShield(depth=8, carry=True)``,
``levers/shield_tracked/``) turns steps that the planner proved safe. ``track_radius``
(:class:`~aenav.shield.history.GridHistory`) sets the radius: the shield at 8 and at the planner's 9,
and both at 12.

    python sota_runs/navigation/levers/track_radius/run.py [--jobs 2]   # -> track_radius/eval.{md,json}

Tuned on training-like episodes: env seeds 7 and 8, never the evaluation suites' seeds nor the MovingAI
maps; every row on the same episodes (those of ``levers/shield_tracked/``), one thread per row, ``--jobs``
rows at a time. A run that stops keeps its rows in ``eval.json`` and the next one measures only the rest.
"""

from __future__ import annotations

import sys
from pathlib import Path

import torch

from aenav.planners import TrackedPlanner
from aenav.planners.forecast import ForecastPlanner
from aenav.shield import SafetyShield

SPEEDS = (0.5, 1.0)
FORECAST = "sota_runs/navigation/forecast_ablation/11_wide_forecaster"  # the forecaster of its time
SHIELD = (
    "every shielded row has the shield with the tracked, carried bound (`SafetyShield(depth=8, carry=True)`) at "
    "the track radius its name gives; the same rows behind the committed shield and the radius it needs (6 cells) "
    "are in `levers/shield_tracked/`"
)
sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder: the risk lever's episodes and rates
from predictive_risk.run import resumable_main, timed_row  # noqa: E402


def _tracked(radius: int | None):
    return lambda: TrackedPlanner(carry=True, track_radius=radius, track_bins=None)


def _forecast(weight: float):
    return lambda: ForecastPlanner.load(FORECAST, carry=True, weight=weight, track_bins=None, static_horizon=3,
                                         boxed_scale=1.0)


ROWS = {  # name: (planner factory, the shield's track_radius, or no shield)
    "predictive_tracked(carry)": (_tracked(None), False),
    "predictive_tracked(carry)+shield(depth=8, carry, track_radius=8)": (_tracked(None), 8),
    "predictive_tracked(carry)+shield(depth=8, carry, track_radius=9)": (_tracked(None), 9),
    "predictive_tracked(carry, track_radius=12)": (_tracked(12), False),
    "predictive_tracked(carry, track_radius=12)+shield(depth=8, carry, track_radius=12)": (_tracked(12), 12),
    # at the weight of its time (2; aenav.planners.forecast.WEIGHT until levers/forecast_carry/ chose 1)
    "forecast(carry)": (_forecast(2.0), False),
    "forecast(carry)+shield(depth=8, carry, track_radius=9)": (_forecast(2.0), 9),
    # the weight that levers/forecast_carry/ chose with the carried bound, alone and behind the same shield
    "forecast(carry, w=1)": (_forecast(1.0), False),
    "forecast(carry, w=1)+shield(depth=8, carry, track_radius=9)": (_forecast(1.0), 9),
}


def run_row(name: str, speed: float) -> dict:
    """One row, in a worker of its own (one thread)."""
    torch.set_num_threads(1)
    make, radius = ROWS[name]
    planner = make()
    if radius is False:
        return timed_row(name, planner, False, speed)
    shielded = SafetyShield(planner, depth=8, carry=True, track_radius=radius, track_steps=None, track_bins=None)
    return timed_row(name, shielded, False, speed)


def main() -> None:
    order = [(name, speed) for speed in SPEEDS for name in ROWS]
    title = "Which obstacles the tracked bound follows"
    resumable_main(__doc__, __file__, title, order, run_row, shield=SHIELD, forecast=FORECAST)


if __name__ == "__main__":
    main()
