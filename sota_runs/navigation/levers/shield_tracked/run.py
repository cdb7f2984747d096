"""A lever on the help itself (issue 15): the shield with the tracked, carried bound. The committed shield
(:class:`aenav.shield.SafetyShield`) checks each step against the three-grid bound
(:mod:`aenav.shield.reachable`), looser than the eight-grid one that ``predictive_tracked`` plans
against, so it turns steps that the planner knows to be safe: behind it the tracked planners do worse
than alone at 1 m/s. ``SafetyShield(depth=8, carry=True)`` checks against the tracked bound, carried from
grid to grid (:mod:`aenav.shield.tracked`); both are sound. The question is whether the shield that
every contender gets would then help, not hinder.

    python sota_runs/navigation/levers/shield_tracked/run.py [--forecast RUN_DIR]   # -> shield_tracked/eval.{md,json}

Tuned on training-like episodes: env seeds 7 and 8, never the evaluation suites' seeds nor the MovingAI
maps; every row on the same episodes, one thread. ``--forecast`` adds the ``forecast`` planner of that
run dir (``forecast.pt``) behind both shields.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import torch

from aenav.planners import TrackedPlanner
from aenav.planners.forecast import ForecastPlanner
from aenav.shield import SafetyShield

SPEEDS = (0.5, 1.0)
sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder: the risk lever's episodes and rates
from predictive_risk.run import EPISODES, timed_row, timed_table, write_lever  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--forecast", default=None, metavar="RUN_DIR", help="also the forecast planner of RUN_DIR")
    args = parser.parse_args()
    torch.set_num_threads(1)
    out = Path(__file__).parent
    planners = {"predictive_tracked(carry)": lambda: TrackedPlanner(carry=True, track_bins=None)}
    if args.forecast:
        # at the weight of its time (2; aenav.planners.forecast.WEIGHT until levers/forecast_carry/ chose 1)
        planners["forecast(carry)"] = lambda: ForecastPlanner.load(args.forecast, carry=True, weight=2.0,
                                                                   track_bins=None, static_horizon=3,
                                                                   boxed_scale=1.0)  # fmt: skip
    command = "python sota_runs/navigation/levers/shield_tracked/run.py" + (
        f" --forecast {args.forecast}" if args.forecast else ""
    )
    rows, started = [], time.time()
    for speed in SPEEDS:
        for name, make in planners.items():
            rows.append(timed_row(name, make(), True, speed))  # the committed shield
            tracked = SafetyShield(make(), depth=8, carry=True, track_steps=None, track_bins=None)
            rows.append(timed_row(f"{name}+shield(depth=8, carry)", tracked, False, speed))
            # written after every row: a stopped run keeps what it measured
            result = {"command": command, "episodes": EPISODES, "rows": rows}
            table = timed_table(command, time.time() - started, rows)
            write_lever(out, "The shield with the tracked, carried bound", result, table)
    print(f"wrote {out / 'eval.md'}", file=sys.stderr)


if __name__ == "__main__":
    main()
