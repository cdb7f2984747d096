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

import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import torch

from aenav.planners.forecast import ForecastPlanner

SPEEDS = (0.5, 1.0)
WEIGHTS = (0.5, 1.0)
FORECAST = "sota_runs/navigation/final/forecast/seed0"
sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder: the risk lever's episodes and rates
from predictive_risk.run import EPISODES, parse_jobs, timed_row, timed_table  # noqa: E402


def run_row(weight: float, speed: float) -> dict:
    """One row, in a worker of its own (one thread)."""
    torch.set_num_threads(1)
    return timed_row(f"forecast(carry, w={weight:g})", ForecastPlanner.load(FORECAST, weight=weight), False, speed)


def main() -> None:
    jobs = parse_jobs(__doc__)
    out = Path(__file__).parent
    command = "python sota_runs/navigation/levers/forecast_carry/run.py"
    order = [(weight, speed) for speed in SPEEDS for weight in WEIGHTS]
    started, rows = time.time(), []
    with ProcessPoolExecutor(jobs) as pool:
        futures = [pool.submit(run_row, *key) for key in order]
        for future in futures:  # in table order, each written as it comes
            rows.append(future.result())
            (out / "eval.json").write_text(
                json.dumps({"command": command, "episodes": EPISODES, "forecast": FORECAST, "rows": rows}, indent=1)
            )
            note = f"Forecaster `{FORECAST}/forecast.pt`, carried bound (the default); {jobs} row(s) at a time. "
            table = timed_table(command, time.time() - started, rows, note, shield="no row is shielded")
            (out / "eval.md").write_text("\n".join(["# The forecast's weight, the bound carried", "", *table]) + "\n")
    print(f"wrote {out / 'eval.md'}", file=sys.stderr)


if __name__ == "__main__":
    main()
