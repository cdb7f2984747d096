"""A classical lever (issue 15): the tracked bound's hypotheses kept per velocity bin, carried box by box.

``levers/information/`` shows where the collisions at 1 m/s come from: decisions whose every branch
dies at the sound bound two steps ahead, because the carried hull of each obstacle spans its whole cell
and a wide range of speeds, where the grids seen allow much less. :mod:`aenav.shield.binned` keeps a
source's hypotheses per velocity bin (8 per cell per step and axis) and carries each box to the next
grid on its own, so that what the frames beyond the history said is kept (``TrackedPlanner(track_bins=8)``,
``ForecastPlanner.load(..., track_bins=8)``). Both bounds are sound (``tests/shield/``).

    python sota_runs/navigation/levers/tracked_bins/run.py [--jobs 2]   # -> tracked_bins/eval.{md,json}
    python sota_runs/navigation/levers/tracked_bins/run.py --latency    # -> tracked_bins/latency.{md,json}

``--latency``: each bare row's ``aenav.evaluation.metrics.latency`` at 1 m/s (one thread, 200 one-robot
calls), run alone on the machine.

Tuned on training-like episodes: env seeds 7 and 8, never the evaluation suites' seeds nor the MovingAI
maps; every row on the same episodes, one thread per row, ``--jobs`` rows at a time. A run that stops
keeps its rows in ``eval.json`` and the next one measures only the rest. The shield is the committed one
(``SafetyShield``'s default, one hull per source) for every shielded row: the same help, whatever the
planner tracks.
"""

from __future__ import annotations

import sys
from functools import partial
from pathlib import Path

import torch

from aenav.planners import TrackedPlanner
from aenav.planners.forecast import ForecastPlanner
from aenav.shield import SafetyShield

SPEEDS = (0.5, 1.0)
BINS = 8
FORECAST = "sota_runs/navigation/forecast_ablation/11_wide_forecaster"  # the forecaster of its time
SHIELD = "the shield is the committed one (`SafetyShield()`: the tracked bound, one hull per source) for every row"
sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder: the risk lever's episodes and rates
from predictive_risk.run import resumable_main, timed_row, write_latency  # noqa: E402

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


def make(kind: str, bins: int | None) -> TrackedPlanner:
    """A row's planner: the tracked one, or ``forecast`` (seed 0), with ``bins`` velocity bins (None: one hull)."""
    if kind == "tracked":
        return TrackedPlanner(track_bins=bins)
    return ForecastPlanner.load(FORECAST, track_bins=bins, static_horizon=3, boxed_scale=1.0)


def run_row(name: str, speed: float) -> dict:
    """One row, in a worker of its own (one thread)."""
    torch.set_num_threads(1)
    kind, bins, shielded = ROWS[name]
    planner = make(kind, bins)
    policy = SafetyShield(planner, track_bins=None) if shielded else planner
    return timed_row(name.removesuffix("+shield"), policy, False, speed) | {"planner": name}


def timings() -> None:
    """``--latency``: the bare rows' latency at 1 m/s, one thread."""
    makers = {name: partial(make, kind, bins) for name, (kind, bins, shielded) in ROWS.items() if not shielded}
    command = "python sota_runs/navigation/levers/tracked_bins/run.py --latency"
    write_latency(Path(__file__).parent, command, "Latency of the tracked bound per velocity bin", makers)


def main() -> None:
    order = [(name, speed) for speed in SPEEDS for name in ROWS]
    title = "The tracked bound's hypotheses kept per velocity bin"
    resumable_main(__doc__, __file__, title, order, run_row, shield=SHIELD, forecast=FORECAST, timings=timings)


if __name__ == "__main__":
    main()
