"""A classical lever (issue 15): the tracked bound's hypotheses kept per velocity bin, carried box by box.

``levers/information/`` shows where the collisions at 1 m/s come from: decisions whose every branch
dies at the sound bound two steps ahead, because the carried hull of each obstacle spans its whole cell
and a wide range of speeds, where the grids seen allow much less. :mod:`aenav.shield.binned` keeps a
source's hypotheses per velocity bin (8 per cell per step and axis) and carries each box to the next
grid on its own, so that what the frames beyond the history said is kept (``TrackedPlanner(track_bins=8)``,
``ForecastPlanner.load(..., track_bins=8)``). Both bounds are sound (``tests/shield/``).

    python sota_runs/navigation/levers/tracked_bins/run.py [--jobs 2]   # -> tracked_bins/eval.{md,json}

Tuned on training-like episodes: env seeds 7 and 8, never the evaluation suites' seeds nor the MovingAI
maps; every row on the same episodes, one thread per row, ``--jobs`` rows at a time. A run that stops
keeps its rows in ``eval.json`` and the next one measures only the rest. The shield is the committed one
(``SafetyShield``'s default, one hull per source) for every shielded row: the same help, whatever the
planner tracks.
"""

from __future__ import annotations

import sys
from pathlib import Path

import torch

from aenav.planners import TrackedPlanner
from aenav.planners.forecast import ForecastPlanner
from aenav.shield import SafetyShield

SPEEDS = (0.5, 1.0)
BINS = 8
FORECAST = "sota_runs/navigation/final/forecast/seed0"
SHIELD = "the shield is the committed one (`SafetyShield()`: the tracked bound, one hull per source) for every row"
sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder: the risk lever's episodes and rates
from predictive_risk.run import parse_jobs, run_resumable, timed_row  # noqa: E402

ROWS = {  # name: (planner, velocity bins or None, shielded)
    "predictive_tracked": ("tracked", None, False),
    f"predictive_tracked(track_bins={BINS})": ("tracked", BINS, False),
    "forecast": ("forecast", None, False),
    f"forecast(track_bins={BINS})": ("forecast", BINS, False),
    "predictive_tracked+shield": ("tracked", None, True),
    f"predictive_tracked(track_bins={BINS})+shield": ("tracked", BINS, True),
    "forecast+shield": ("forecast", None, True),
    f"forecast(track_bins={BINS})+shield": ("forecast", BINS, True),
}


def run_row(name: str, speed: float) -> dict:
    """One row, in a worker of its own (one thread)."""
    torch.set_num_threads(1)
    kind, bins, shielded = ROWS[name]
    planner = TrackedPlanner(track_bins=bins) if kind == "tracked" else ForecastPlanner.load(FORECAST, track_bins=bins)
    policy = SafetyShield(planner) if shielded else planner
    return timed_row(name.removesuffix("+shield"), policy, False, speed) | {"planner": name}


def main() -> None:
    jobs = parse_jobs(__doc__)
    out = Path(__file__).parent
    command = "python sota_runs/navigation/levers/tracked_bins/run.py"
    order = [(name, speed) for speed in SPEEDS for name in ROWS]
    note = f"Forecaster `{FORECAST}/forecast.pt`; {jobs} row(s) at a time. "
    title = "The tracked bound's hypotheses kept per velocity bin"
    run_resumable(out, command, title, order, run_row, jobs, note=note, shield=SHIELD, forecast=FORECAST)
    print(f"wrote {out / 'eval.md'}", file=sys.stderr)


if __name__ == "__main__":
    main()
