"""A classical lever (issue 15): how far the tracked bound refines a carried hull, and what it paints.

Where the collisions at 1 m/s come from: in `forecast`'s (seed 0) 17 collisions on env seed 7's 1000
episodes, the bound was never wrong. 15 of them were an obstacle entering the cell that the robot
stood in (its step starts there, so no heading escapes it at that decision), after decisions whose
every branch died at the bound two steps ahead: the bound is sound but wide. A privileged planner
searching against boxes around the true obstacle states (place ± 0.25 cells, velocity ± 0.1 cells per
step) lost 1 of those 1000 episodes; at ± 0.5 cells and exact velocity, 4. The carried hull of
:mod:`aenav.shield.tracked` spans its whole cell and 0.375 cells per step of velocity (medians), so
its bound two steps ahead spans 1.7 cells per axis and obstacle where the frames allow about 0.9.

Two changes, both sound: ``prior_levels`` refinements of a carried hull (2: the committed one per axis;
4: two per axis), and the bound painted as the intersection of the last two levels' kept boxes
(``GridHistory.paint_levels = 2``; each level splits one axis, so its boxes are fine along that axis
and as wide as the hull along the other; each level's union covers every obstacle), where the
committed bound paints the last level's alone.

    python sota_runs/navigation/levers/tracked_refine/run.py [--jobs 2]   # -> tracked_refine/eval.{md,json}

Tuned on training-like episodes: env seeds 7 and 8, never the evaluation suites' seeds nor the MovingAI
maps; every row on the same episodes, one thread per row, ``--jobs`` rows at a time. A run that stops
keeps its rows in ``eval.json`` and the next one measures only the rest. The shielded rows' shield is
``SafetyShield``'s default (the tracked, carried bound) with the same refinements and painting as the
planner's bound: the help changes with the bound.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import torch

from aenav.planners import TrackedPlanner
from aenav.planners.forecast import ForecastPlanner
from aenav.shield import SafetyShield

SPEEDS = (0.5, 1.0)
FORECAST = "sota_runs/navigation/final/forecast/seed0"
SHIELD = "the shield is `SafetyShield`'s default with the refinements and painting of its row's bound"
sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder: the risk lever's episodes and rates
from predictive_risk.run import EPISODES, parse_jobs, run_side_by_side, timed_row, timed_table, write_lever  # noqa: E402

ROWS = {  # name: (planner, prior_levels, both levels painted, shielded)
    "predictive_tracked": ("tracked", 2, False, False),
    "predictive_tracked(prior_levels=4)": ("tracked", 4, False, False),
    "predictive_tracked(prior_levels=4, two levels)": ("tracked", 4, True, False),
    "predictive_tracked(prior_levels=6, two levels)": ("tracked", 6, True, False),
    "forecast": ("forecast", 2, False, False),
    "forecast(prior_levels=4, two levels)": ("forecast", 4, True, False),
    "predictive_tracked+shield": ("tracked", 2, False, True),
    "predictive_tracked(prior_levels=4, two levels)+shield": ("tracked", 4, True, True),
    "forecast+shield": ("forecast", 2, False, True),
    "forecast(prior_levels=4, two levels)+shield": ("forecast", 4, True, True),
}


def run_row(name: str, speed: float) -> dict:
    """One row, in a worker of its own (one thread)."""
    torch.set_num_threads(1)
    kind, prior_levels, both, shielded = ROWS[name]
    planner = TrackedPlanner() if kind == "tracked" else ForecastPlanner.load(FORECAST)
    policy = SafetyShield(planner) if shielded else planner
    for history in {planner.history, policy.history}:
        history.prior_levels, history.paint_levels = prior_levels, 2 if both else 1
    return timed_row(name.removesuffix("+shield"), policy, False, speed) | {"planner": name}


def main() -> None:
    jobs = parse_jobs(__doc__)
    out = Path(__file__).parent
    command = "python sota_runs/navigation/levers/tracked_refine/run.py"
    order = [(name, speed) for speed in SPEEDS for name in ROWS]
    done: dict[tuple[str, float], dict] = {}
    if (out / "eval.json").exists():  # an earlier run's rows, kept (with their own seconds)
        kept = json.loads((out / "eval.json").read_text())
        if kept.get("episodes") == EPISODES and kept.get("forecast") == FORECAST:
            done = {
                (row["planner"], row["speed"]): row for row in kept["rows"] if (row["planner"], row["speed"]) in order
            }
    started = time.time()
    note = f"Forecaster `{FORECAST}/forecast.pt`; {jobs} row(s) at a time. "

    def each(key: tuple, row: dict) -> None:
        done[key] = row
        rows = [done[key] for key in order if key in done]
        result = {"command": command, "episodes": EPISODES, "forecast": FORECAST, "rows": rows}
        table = timed_table(command, time.time() - started, rows, note, shield=SHIELD)
        write_lever(out, "How far the tracked bound refines a carried hull, and what it paints", result, table)

    run_side_by_side(run_row, [key for key in order if key not in done], jobs, each)
    print(f"wrote {out / 'eval.md'}", file=sys.stderr)


if __name__ == "__main__":
    main()
