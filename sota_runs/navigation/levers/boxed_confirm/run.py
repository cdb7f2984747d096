"""``levers/boxed_many/``'s best learned row on fresh episodes: is its lead over ``predictive_boxed`` real?

``boxed_many/`` found the forecast ranking every decision but the boxed-in ones, which a classical second search
at a scale of 16 ranks (``forecast[boxed_scale=16,boxed_weight=0]``), ahead of ``predictive_boxed`` at 1 m/s by
+0.11 ± 0.06 points, under two standard errors, and that row was picked after ``boxed/`` had seen a fifth of those
episodes. So it is asked again here on episodes that no lever has seen (env seeds 17–26, 1000 each, 1 m/s), bare
and behind the shield, the criterion fixed before the run: the row is a candidate for the configuration only where
its mean paired difference exceeds twice its standard error both bare and shielded.

    python sota_runs/navigation/levers/boxed_confirm/run.py [--jobs 2]   # -> boxed_confirm/eval.{md,json}
"""

from __future__ import annotations

import sys
from functools import partial
from pathlib import Path

from aenav.evaluation.policies import load_policy

sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder
from boxed_many.run import FORECAST, REFERENCE, paired
from predictive_risk.run import named_row, resumable_main

SEEDS = tuple(range(17, 27))
CANDIDATE = "forecast[boxed_scale=16,boxed_weight=0]"
ROWS = {REFERENCE: REFERENCE, CANDIDATE: f"{CANDIDATE}:{FORECAST}"}
ROWS |= {f"shield:{name}": f"shield:{spec}" for name, spec in ROWS.items()}
"""Row name -> its policy spec, as in ``boxed_many/``."""


def make(name: str):
    return load_policy(ROWS[name])[1]


run_row = partial(named_row, make)


def main() -> None:
    order = [(name, 1.0) for name in ROWS]
    title = f"Is `{CANDIDATE}` ahead of `{REFERENCE}` on fresh episodes? (10,000 at 1 m/s)"
    resumable_main(__doc__, __file__, title, order, run_row, shield="rows named shield: are behind the shield of "
                   "the evaluation (`shield:`)", forecast=FORECAST, seeds=SEEDS, extra=paired)  # fmt: skip


if __name__ == "__main__":
    main()
