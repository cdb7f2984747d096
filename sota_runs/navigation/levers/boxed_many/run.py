"""``levers/boxed/`` again on five times its episodes: is the learned forecast ahead of the classical second
search at all (issue 15)?

On ``boxed/``'s 2,000 episodes per speed every contender at 1 m/s lies within 0.4 points of every other,
and a point there is 20 episodes: the standard error of one row's success is about 0.2 points, so
``forecast`` with the second search behind ``predictive_boxed`` by 0.2 says nothing either way. Here the
same question is asked on 10,000 episodes per speed (env seeds 7–16, 1,000 each), each row as the
evaluation builds it (``aenav.evaluation.policies.load_policy``'s specs: the configuration's forecaster
and its one-step search on settled grids, the shield of ``shield:``), and every row is set against
``predictive_boxed`` seed by seed on the same episodes: the mean of the ten paired differences and its
standard error, which the shared episodes make smaller than either row's own.

    python sota_runs/navigation/levers/boxed_many/run.py [--jobs 2]   # -> boxed_many/eval.{md,json}

Training-like episodes only, never the evaluation suites' seeds nor the MovingAI maps; one thread per row,
``--jobs`` rows at a time. A run that stops keeps its rows in ``eval.json`` and the next measures the rest.
"""

from __future__ import annotations

import statistics
import sys
from functools import partial
from pathlib import Path

from aenav.evaluation.policies import load_policy
from aenav.forecast import load_forecaster

FORECAST = "sota_runs/navigation/forecast_ablation/11_wide_forecaster"  # the forecaster of its time
SEEDS = tuple(range(7, 17))
SPEEDS = (1.0, 0.5)
REFERENCE = "predictive_boxed"
sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder: the episodes, rates and privileged ranking
from forecast.run import TruthRanked  # noqa: E402
from predictive_risk.run import named_row, resumable_main  # noqa: E402

ROWS = {
    "predictive_tracked": "predictive_tracked",
    REFERENCE: REFERENCE,
    "forecast": f"forecast[boxed_scale=1]:{FORECAST}",
    "forecast[boxed_scale=4]": f"forecast[boxed_scale=4]:{FORECAST}",
    "forecast[boxed_scale=16,boxed_weight=0]": f"forecast[boxed_scale=16,boxed_weight=0]:{FORECAST}",
    "shield:predictive_boxed": "shield:predictive_boxed",
    "shield:forecast": f"shield:forecast[boxed_scale=1]:{FORECAST}",
    "shield:forecast[boxed_scale=4]": f"shield:forecast[boxed_scale=4]:{FORECAST}",
    "truth(boxed_scale=4, boxed_weight=4) *(privileged)*": None,
}
"""Row name -> its policy spec (``aenav evaluate --policy``'s); None: the privileged ceiling of ``boxed/``, the
true future grids in place of the forecast in the second search alone."""


def make(name: str):
    spec = ROWS[name]
    if spec is None:
        return TruthRanked(load_forecaster(FORECAST), boxed_scale=4, weight=0.0, boxed_weight=4.0)
    return load_policy(spec)[1]


def paired(rows: list[dict], reference: str = REFERENCE, planners: set[str] | None = None) -> list[str]:
    """Each row (of ``planners``; None: every one) against ``reference`` with the same help (bare or shielded),
    seed by seed on the same episodes (``rows`` may hold reference rows that another lever measured on them)."""
    by_key = {(r["planner"], r["speed"]): r for r in rows}
    n = len(rows[0]["seeds"]) if rows else 0  # the lever's seeds (boxed_confirm/ passes its own)
    lines = ["", f"Against `{reference}` with the same help (bare rows against it bare, shielded rows against it "
             "behind the shield), on the same episodes: the mean over the seeds of the difference in success, in "
             f"points, ± its standard error (the spread of the {n} paired differences / √{n}).", "",
             "| planner | v_max (m/s) | against | difference (points) |", "| --- | ---: | --- | ---: |"]  # fmt: skip
    for row in rows:
        against = ("shield:" if row["planner"].startswith("shield:") else "") + reference
        other = by_key.get((against, row["speed"]))
        if other is None or row["planner"] == against or (planners is not None and row["planner"] not in planners):
            continue
        ours, theirs = ({str(k): v["success"] for k, v in r["seeds"].items()} for r in (row, other))  # JSON: str
        diff = [100 * (ours[s] - theirs[s]) for s in sorted(ours.keys() & theirs.keys())]
        error = statistics.stdev(diff) / len(diff) ** 0.5 if len(diff) > 1 else float("nan")
        mean = statistics.mean(diff)
        lines.append(f"| {row['planner']} | {row['speed']:g} | {against} | {mean:+.2f} ± {error:.2f} |")
    return lines


run_row = partial(named_row, make)


def main() -> None:
    order = [(name, speed) for speed in SPEEDS for name in ROWS]
    title = "Is the learned forecast ahead of the classical second search? (10,000 episodes per speed)"
    resumable_main(__doc__, __file__, title, order, run_row, shield="rows named shield: are behind the shield of "
                   "the evaluation (`shield:`)", forecast=FORECAST, seeds=SEEDS, extra=paired)  # fmt: skip


if __name__ == "__main__":
    main()
