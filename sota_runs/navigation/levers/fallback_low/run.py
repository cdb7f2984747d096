"""The fallback at lower thresholds: the forecast as a constraint, trusted less (issue 15).

``levers/longer_forecast/`` measured both uses of the forecast on ``narrow_boxed/``'s 1 m/s episodes against the
configuration: handed the true future, the fallback (where the bound boxes a robot in, search again against the
bound's cells forecast above a threshold) is +0.63 points and the ranking +0.42; with the learned forecast the
ranking is level and the fallback at 0.01 is −0.53 (−0.45 with a forecaster trained eight times longer). A lower
threshold keeps more of the bound's cells in the second look: at 0 it is the bound itself and the fallback changes
nothing, so between the two there may be a threshold that frees a boxed-in robot where the forecast is sure and
keeps the bound elsewhere. Here the configuration (its forecaster, ``final/forecast/seed0``) with
``fallback=0.003`` and ``0.001``, bare and behind the evaluation's shield, on the same episodes (env seeds 7–16,
1,000 each: training-like, never the evaluation suites nor the MovingAI maps), paired with the configuration's rows
measured in ``narrow_boxed/``.

    python sota_runs/navigation/levers/fallback_low/run.py [--jobs 2]  # -> fallback_low/eval.{md,json}

Criterion, fixed before the run: a threshold is a candidate for the configuration where, at 1 m/s, it is ahead of
the configuration by more than two standard errors bare and behind the shield; only then is it run at 0.5 m/s,
where it must lose nothing beyond two standard errors.
"""

from __future__ import annotations

import sys
from functools import partial
from pathlib import Path

from aenav.evaluation.policies import load_policy

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # the levers' folder
from boxed_many.run import SEEDS, SPEEDS  # noqa: E402
from narrow_boxed.run import against_adopted  # noqa: E402
from predictive_risk.run import named_row, resumable_main  # noqa: E402

FORECAST = "sota_runs/navigation/final/forecast/seed0"
THRESHOLDS = (0.003, 0.001)
ROWS = {f"{shield}forecast[fallback={tau:g}]": f"{shield}forecast[fallback={tau:g}]:{FORECAST}"
        for tau in THRESHOLDS for shield in ("", "shield:")}  # fmt: skip
"""Row name -> its policy spec (``aenav evaluate --policy``'s)."""
SLOW: tuple[str, ...] = ()
"""The rows measured at 0.5 m/s too: those of a threshold that meets the criterion at 1 m/s."""


def make(name: str):
    return load_policy(ROWS[name])[1]


def against(rows: list[dict]) -> list[str]:
    """Each row against the configuration with the same help, on the same episodes."""
    return against_adopted(rows, set(ROWS))


run_row = partial(named_row, make)


def main() -> None:
    order = [(name, speed) for speed in SPEEDS for name in ROWS if speed == max(SPEEDS) or name in SLOW]
    title = "The fallback at lower thresholds: the forecast as a constraint, trusted less"
    resumable_main(__doc__, __file__, title, order, run_row, shield="rows named shield: are behind the shield of "
                   "the evaluation (`shield:`)", forecast=FORECAST, seeds=SEEDS, extra=against)  # fmt: skip


if __name__ == "__main__":
    main()
