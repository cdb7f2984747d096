"""A lever for both tracked planners (issue 15): how they choose where the bound boxes them in.

At 1 m/s nearly every collision follows a decision where no branch survived the search's horizon
against the sound bound (``levers/information/``). There the search still takes the deepest branch
and, among those, the one that ends nearest the target, its ranking's risk term (``predictive_tracked``:
0.25 m times the share of the 3×3 cells around a node that the bound holds a step later; ``forecast``:
that plus 1 m times the forecast probability that the node's cell is entered) weighed at the weights
chosen for every decision. ``PredictivePlanner(boxed_scale=s)`` searches such robots again with the risk
term times ``s``, so that among steps it cannot prove safe it weighs how likely each is to be entered
more than how near the target it ends. The classical planner's risk and the learned forecast get the
same scale, so the comparison stays like with like.

    python sota_runs/navigation/levers/boxed/run.py [--jobs 2]   # -> boxed/eval.{md,json}

Tuned on training-like episodes: env seeds 7 and 8, never the evaluation suites' seeds nor the MovingAI
maps; every row on the same episodes, one thread per row, ``--jobs`` rows at a time. A run that stops
keeps its rows in ``eval.json`` and the next one measures only the rest.
"""

from __future__ import annotations

import sys
from functools import partial
from pathlib import Path

from aenav.forecast import load_forecaster
from aenav.planners import TrackedPlanner
from aenav.planners.forecast import ForecastPlanner

FORECAST = "sota_runs/navigation/forecast_ablation/11_wide_forecaster"  # the forecaster of its time
SCALES = (1, 4, 16, 100)  # 1: the planners' default (no second search)
SPEEDS = (1.0, 0.5)
SHIELD = "no row is shielded"
sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder: the risk lever's episodes and rates
from forecast.run import TruthRanked  # noqa: E402
from predictive_risk.run import named_row, resumable_main  # noqa: E402

KINDS = ("predictive_tracked", "forecast")
ROWS = {f"{kind}(boxed_scale={scale})": (kind, scale, {}) for kind in KINDS for scale in SCALES}
# The forecast's own weight again (1: chosen without the second search, levers/forecast_carry/), at a scale of 16;
# and the forecast left out of the second search alone (boxed_weight=0): it ranks every other decision.
ROWS |= {f"forecast(weight={weight}, boxed_scale=16)": ("forecast", 16, {"weight": weight}) for weight in (0.5, 2)}
ROWS |= {f"forecast(boxed_scale={scale}, boxed_weight=0)": ("forecast", scale, {"boxed_weight": 0.0})
         for scale in (4, 16)}  # fmt: skip
# Privileged: the true future grids in place of the forecast, in the second search alone (weight 0 elsewhere: the
# tracked planner's other decisions), the most that a forecast of the boxed-in decisions can give.
ROWS |= {f"truth(boxed_scale=4, boxed_weight={w}) *(privileged)*": ("truth", 4, {"weight": 0.0, "boxed_weight": w})
         for w in (4, 16)}  # fmt: skip


def make(name: str):
    kind, scale, options = ROWS[name]
    if kind == "forecast":
        return ForecastPlanner.load(FORECAST, boxed_scale=scale, static_horizon=3, **options)
    if kind == "truth":
        return TruthRanked(load_forecaster(FORECAST), boxed_scale=scale, static_horizon=3, **options)
    return TrackedPlanner(boxed_scale=scale)


run_row = partial(named_row, make)


def main() -> None:
    order = [(name, speed) for speed in SPEEDS for name in ROWS]
    title = "How the tracked planners choose where the bound boxes them in"
    resumable_main(__doc__, __file__, title, order, run_row, shield=SHIELD, forecast=FORECAST)


if __name__ == "__main__":
    main()
