"""A classical lever (issue 15): the shield with the planner's own bound, kept per velocity bin.

``levers/tracked_bins/`` showed that the binned bound (:mod:`aenav.shield.binned`) lifts both tracked
planners alone at 1 m/s, and that behind the committed shield (one hull per source) they keep less of
it: the shield turns steps that the finer bound proved safe. Here the shield tracks with the same bins
(``SafetyShield(track_bins=8)``), so around a binned planner it takes the planner's own tracks
(:attr:`aenav.shield.history.GridHistory.peer`); and, so that every contender's help is known, A* is
measured behind either shield. The binned tracker is the one of this commit: a source from scratch
keeps one hull until its last level (``tracked_bins/`` binned all eight).

    python sota_runs/navigation/levers/shield_bins/run.py [--jobs 2]   # -> shield_bins/eval.{md,json}
    python sota_runs/navigation/levers/shield_bins/run.py --latency    # -> shield_bins/latency.{md,json}

``--latency``: the binned rows' ``aenav.evaluation.metrics.latency`` at 1 m/s (one thread, 200
one-robot calls), alone and behind either shield, run alone on the machine.

Tuned on training-like episodes: env seeds 7 and 8, never the evaluation suites' seeds nor the MovingAI
maps; every row on the same episodes, one thread per row, ``--jobs`` rows at a time. A run that stops
keeps its rows in ``eval.json`` and the next one measures only the rest.
"""

from __future__ import annotations

import sys
from functools import partial
from pathlib import Path

from aenav.planners import AStarPlanner, TrackedPlanner
from aenav.planners.forecast import ForecastPlanner
from aenav.shield import SafetyShield

SPEEDS = (0.5, 1.0)
BINS = 8
FORECAST = "sota_runs/navigation/forecast_ablation/11_wide_forecaster"  # the forecaster of its time
SHIELD = ("`+shield` is the committed shield (`SafetyShield()`, one hull per source), "
          f"`+shield(track_bins={BINS})` the same shield with the binned bound")  # fmt: skip
sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder: the risk lever's episodes and rates
from predictive_risk.run import named_row, resumable_main, write_latency  # noqa: E402

ROWS = {  # name: (planner, the planner's velocity bins, the shield's: None = one hull, False = no shield)
    f"predictive_tracked(track_bins={BINS})": ("tracked", BINS, False),
    f"forecast(track_bins={BINS})": ("forecast", BINS, False),
    f"predictive_tracked(track_bins={BINS})+shield": ("tracked", BINS, None),
    f"forecast(track_bins={BINS})+shield": ("forecast", BINS, None),
    f"predictive_tracked(track_bins={BINS})+shield(track_bins={BINS})": ("tracked", BINS, BINS),
    f"forecast(track_bins={BINS})+shield(track_bins={BINS})": ("forecast", BINS, BINS),
    "astar+shield": ("astar", None, None),
    f"astar+shield(track_bins={BINS})": ("astar", None, BINS),
}


def make(name: str):
    """A row's policy: the planner (``forecast``: seed 0), behind the shield it names."""
    kind, bins, shield = ROWS[name]
    if kind == "astar":
        planner = AStarPlanner()
    elif kind == "tracked":
        planner = TrackedPlanner(track_bins=bins)
    else:
        planner = ForecastPlanner.load(FORECAST, track_bins=bins, static_horizon=3, boxed_scale=1.0)
    return planner if shield is False else SafetyShield(planner, track_bins=shield)


run_row = partial(named_row, make)


def timings() -> None:
    """``--latency``: the binned rows' latency at 1 m/s, one thread."""
    makers = {name: partial(make, name) for name, (kind, _, _) in ROWS.items() if kind != "astar"}
    command = "python sota_runs/navigation/levers/shield_bins/run.py --latency"
    write_latency(Path(__file__).parent, command, "Latency of the binned bound, alone and behind either shield", makers)


def main() -> None:
    order = [(name, speed) for speed in reversed(SPEEDS) for name in ROWS]
    title = "The shield with the planner's own bound, per velocity bin"
    resumable_main(__doc__, __file__, title, order, run_row, shield=SHIELD, forecast=FORECAST, timings=timings)


if __name__ == "__main__":
    main()
