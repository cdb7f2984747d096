"""A learned lever again (issue 15): the forecast's weight, now that the tracked bound is carried.
``forecast``'s weight (2 metres per unit of forecast probability, :data:`aenav.planners.forecast.WEIGHT`)
was chosen against the bound from scratch (``levers/forecast/``). Carried, the bound is narrower, so
fewer steps are left that it cannot prove safe, and the forecast's ranking may cost more path than it
saves collisions: behind no shield, ``forecast`` is below ``predictive_tracked`` at 0.5 m/s on these
episodes (``levers/track_radius/``, the same episodes: its rows are w = 2 and w = 0).

    python sota_runs/navigation/levers/forecast_carry/run.py [--jobs 2]   # -> forecast_carry/eval.{md,json}

Tuned on training-like episodes: env seeds 7 and 8, never the evaluation suites' seeds nor the MovingAI
maps; one thread per row, ``--jobs`` rows at a time.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import torch

from aenav.planners.forecast import ForecastPlanner

SPEEDS = (0.5, 1.0)
WEIGHTS = (0.5, 1.0)
FORECAST = "sota_runs/navigation/forecast_ablation/11_wide_forecaster"  # the forecaster of its time
sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder: the risk lever's episodes and rates
from predictive_risk.run import EPISODES, parse_jobs, run_side_by_side, timed_row, timed_table, write_lever  # noqa: E402


def run_row(weight: float, speed: float) -> dict:
    """One row, in a worker of its own (one thread)."""
    torch.set_num_threads(1)
    # one hull per source, three search steps on settled grids too: its time's planner
    planner = ForecastPlanner.load(FORECAST, weight=weight, track_bins=None, static_horizon=3, boxed_scale=1.0)
    return timed_row(f"forecast(carry, w={weight:g})", planner, False, speed)


def main() -> None:
    jobs = parse_jobs(__doc__)
    out = Path(__file__).parent
    command = "python sota_runs/navigation/levers/forecast_carry/run.py"
    order = [(weight, speed) for speed in SPEEDS for weight in WEIGHTS]
    started, rows = time.time(), []

    def each(key: tuple, row: dict) -> None:
        rows.append(row)
        note = f"Forecaster `{FORECAST}/forecast.pt`, carried bound (the default); {jobs} row(s) at a time. "
        result = {"command": command, "episodes": EPISODES, "forecast": FORECAST, "rows": rows}
        table = timed_table(command, time.time() - started, rows, note, shield="no row is shielded")
        write_lever(out, "The forecast's weight, the bound carried", result, table)

    run_side_by_side(run_row, order, jobs, each)
    print(f"wrote {out / 'eval.md'}", file=sys.stderr)


if __name__ == "__main__":
    main()
