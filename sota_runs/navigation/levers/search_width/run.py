"""A classical lever for both tracked planners (issue 15): how wide the heading search is.

At 1 m/s nearly every collision follows a decision where no branch survived the search's horizon
against the sound bound (``levers/information/``). The search tries ``branching`` headings (plus the
straight one and the guide's) from each node and keeps the ``beam`` nodes per robot that are closest
to the target, so a way out that leads away from the target can be pruned at depth 1 or 2 in favour
of nodes that all die at depth 3. Here ``predictive_tracked`` and ``forecast`` (seed 0's forecaster)
search wider: more headings, a wider beam, or both, bare and behind the committed shield
(``SafetyShield()``, whose own check does not change with the planner's search).

    python sota_runs/navigation/levers/search_width/run.py [--jobs 2]   # -> search_width/eval.{md,json}

Tuned on training-like episodes: env seeds 7 and 8, never the evaluation suites' seeds nor the MovingAI
maps; every row on the same episodes, one thread per row, ``--jobs`` rows at a time. A run that stops
keeps its rows in ``eval.json`` and the next one measures only the rest.
"""

from __future__ import annotations

import sys
from functools import partial
from pathlib import Path

from aenav.planners import TrackedPlanner
from aenav.planners.forecast import ForecastPlanner
from aenav.shield import SafetyShield

FORECAST = "sota_runs/navigation/forecast_ablation/11_wide_forecaster"  # the forecaster of its time
WIDTHS = ((8, 16), (16, 16), (8, 64), (16, 64))  # (branching, beam); (8, 16): the planners' default
SHIELD = "`+shield` is the committed shield (`SafetyShield()`: tracked, carried, binned), the same help for every row"
sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder: the risk lever's episodes and rates
from predictive_risk.run import named_row, resumable_main  # noqa: E402


def name_of(kind: str, branching: int, beam: int, shielded: bool) -> str:
    return f"{kind}(branching={branching}, beam={beam})" + ("+shield" if shielded else "")


ROWS = {
    name_of(kind, branching, beam, shielded): (kind, branching, beam, shielded)
    for shielded in (False, True)
    for kind in ("predictive_tracked", "forecast")
    for branching, beam in WIDTHS
}


def make(name: str):
    kind, branching, beam, shielded = ROWS[name]
    if kind == "forecast":
        planner = ForecastPlanner.load(FORECAST, branching=branching, beam=beam, static_horizon=3, boxed_scale=1.0)
    else:
        planner = TrackedPlanner(branching=branching, beam=beam)
    return SafetyShield(planner) if shielded else planner


run_row = partial(named_row, make)


def main() -> None:
    order = [(name, 1.0) for name in ROWS]  # the speed where the collisions are
    title = "How wide the tracked planners search"
    resumable_main(__doc__, __file__, title, order, run_row, shield=SHIELD, forecast=FORECAST)


if __name__ == "__main__":
    main()
