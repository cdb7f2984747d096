"""Half the velocity bins for the configuration's batch time (issue 15): what does the bound lose?

With the narrow forecaster (``levers/narrow_boxed/``) the binned tracker is the largest part of a moving batch
decision (``sota_runs/benchmarks/parts/``), and its work grows with the boxes each source keeps, one per velocity
bin (``aenav.shield.binned``, 8 per cell per step and axis). Here the configuration (``final/forecast/seed0``) and
its shield track with 4 (``aenav evaluate --track-bins 4``'s ``load_policy(..., track_bins=4)``) on
``narrow_boxed/``'s 1 and 0.5 m/s episodes (``boxed_many/``'s env seeds 7–16, 1,000 each: training-like, never the
evaluation suites nor the MovingAI maps), paired seed by seed with its candidate rows, which are the configuration
(the same forecaster, bit for bit, and second search).

    python sota_runs/navigation/levers/fewer_bins/run.py [--jobs 2]   # -> fewer_bins/eval.{md,json}
    python sota_runs/navigation/levers/fewer_bins/run.py --latency    # -> fewer_bins/latency.{md,json}

A measurement, not a candidate yet: the configuration would take it only with no loss beyond two standard errors
at 0.5 m/s as well, and every evaluation made again (the 0.5 m/s rows were run after the 1 m/s ones, with this
criterion written before them).
"""

from __future__ import annotations

import sys
from functools import partial
from pathlib import Path

from aenav.evaluation.policies import load_policy

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # the levers' folder
from boxed_many.run import SEEDS  # noqa: E402
from narrow_boxed.run import against_adopted  # noqa: E402
from predictive_risk.run import named_row, resumable_main, write_latency  # noqa: E402

FORECAST = "sota_runs/navigation/final/forecast/seed0"
BINS = 4
ROWS = {f"forecast[track_bins={BINS}]": f"forecast:{FORECAST}", f"shield:forecast[track_bins={BINS}]":
        f"shield:forecast:{FORECAST}"}  # fmt: skip
"""Row name -> its policy spec, loaded with ``track_bins=BINS``."""


def make(name: str, bins: int | None = BINS):
    return load_policy(ROWS[name], track_bins=bins)[1]


def against(rows: list[dict]) -> list[str]:
    """Each row against the configuration with the same help, on the same episodes."""
    return against_adopted(rows, set(ROWS))


def timings() -> None:
    """``--latency``: the configuration behind its shield with 8 bins and with 4, at 1 m/s (one thread)."""
    shielded = f"shield:forecast[track_bins={BINS}]"
    makers = {"shield:forecast (8 bins)": partial(make, shielded, ...), shielded: partial(make, shielded)}
    command = "python sota_runs/navigation/levers/fewer_bins/run.py --latency"
    write_latency(HERE, command, "Latency of the configuration with 8 velocity bins and with 4", makers)


run_row = partial(named_row, make)


def main() -> None:
    order = [(name, speed) for speed in (1.0, 0.5) for name in ROWS]
    title = f"Half the velocity bins ({BINS}): what the bound loses at 1 and 0.5 m/s"
    resumable_main(__doc__, __file__, title, order, run_row, shield="rows named shield: are behind the shield of "
                   "the evaluation (`shield:`), with the same bins", forecast=FORECAST, timings=timings, seeds=SEEDS,
                   extra=against)  # fmt: skip


if __name__ == "__main__":
    main()
