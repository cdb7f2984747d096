"""A sixth of the forecaster and the classical second search: the configuration's success at less batch time?

Per robot at B = 1024 the configuration's moving decision is about nine times issue 15's 100 µs, and its
forecaster is about half of it (``sota_runs/benchmarks/parts/``), though a forecast used as a ranking is worth
a few tenths of a point at most (``levers/boxed_many/``: the privileged true future in the second search +0.40
at 1 m/s; the ablation's ``2_no_forecast`` row). Two changes are asked together here, each measured before on
other episodes: the forecaster of ``forecast_arch/``'s ``narrow_16_mixed_speeds`` (16 channels, dilations
[1, 2, 3, 4]: 9,475 parameters against 32,771, a 10-cell margin against 15), trained as the configuration's
(6,000 updates, ``forecast.speed_mix=4``, seed 0; ``run.py train``); and the classical second search of
``predictive_boxed`` for the robots the bound boxes in (``boxed_scale=4``: level with ``predictive_boxed`` on
``boxed_many/``'s episodes, where the configuration is 0.17 points behind it at 1 m/s).

    python sota_runs/navigation/levers/narrow_boxed/run.py train      # -> narrow_boxed/forecaster/
    python sota_runs/navigation/levers/narrow_boxed/run.py [--jobs 2]  # -> narrow_boxed/eval.{md,json}
    python sota_runs/navigation/levers/narrow_boxed/run.py --latency  # -> narrow_boxed/latency.{md,json}

The episodes are ``boxed_many/``'s (env seeds 7–16, 1,000 each, at 1 and 0.5 m/s: training-like, never the
evaluation suites nor the MovingAI maps), so the candidate is paired seed by seed with the rows measured there
(the configuration, its ``boxed_scale=4`` twin, ``predictive_boxed``; the evaluation is deterministic: one of
them, ``predictive_boxed`` at 1 m/s, is measured again here and must equal its row there).

Criterion, fixed before the run: the candidate replaces the configuration where its mean paired difference
against it is above minus two standard errors bare and shielded at both speeds (no loss of success that
these episodes can show), and ``--latency`` reads its per-robot batch time lower.
"""

from __future__ import annotations

import json
import subprocess
import sys
from functools import partial
from pathlib import Path

from aenav.evaluation.policies import load_policy

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[3]
sys.path.insert(0, str(HERE.parent))  # the levers' folder
from boxed_many.run import FORECAST, REFERENCE, SEEDS, SPEEDS, paired  # noqa: E402
from predictive_risk.run import named_row, resumable_main, write_latency  # noqa: E402

CANDIDATE_FORECAST = "sota_runs/navigation/levers/narrow_boxed/forecaster"
TRAIN = ["forecast.seed=0", "forecast.speed_mix=4", "forecast.updates=6000", "forecast.channels=16",
         "forecast.dilations=[1,2,3,4]"]  # fmt: skip
"""The configuration's training (``sota_runs/navigation/run.sh``'s ``train_forecaster``) with the narrow network."""
CONFIGURATION = "forecast"
CANDIDATE = "forecast[boxed_scale=4]"
ROWS = {f"{CANDIDATE}, narrow": f"{CANDIDATE}:{CANDIDATE_FORECAST}", REFERENCE: REFERENCE,
        f"shield:{CANDIDATE}, narrow": f"shield:{CANDIDATE}:{CANDIDATE_FORECAST}"}  # fmt: skip
"""Row name -> its policy spec, as in ``boxed_many/``; ``predictive_boxed`` bare is measured again (the check)."""
CHECK = 1.0
"""The speed of the check."""
MEASURED = {CONFIGURATION, CANDIDATE, REFERENCE}
"""``boxed_many/``'s rows (bare and shielded) that the candidate is set against."""


def built(spec: str):
    return load_policy(spec)[1]


def make(name: str):
    return built(ROWS[name])


def measured_there() -> list[dict]:
    """``boxed_many/``'s rows of :data:`MEASURED`, on these episodes."""
    rows = json.loads((HERE.parent / "boxed_many" / "eval.json").read_text())["rows"]
    return [r for r in rows if r["planner"].removeprefix("shield:") in MEASURED]


ADOPTED = f"{CANDIDATE}, narrow"
"""The rows that became the configuration (bare; ``shield:`` before it behind the shield): later levers on these
episodes pair theirs with them (:func:`against_adopted`)."""


def against_adopted(rows: list[dict], planners: set[str]) -> list[str]:
    """``planners``' rows against the configuration with the same help, on these episodes (its rows measured here)."""
    there = json.loads((HERE / "eval.json").read_text())["rows"]
    return paired(rows + [r for r in there if r["planner"].removeprefix("shield:") == ADOPTED], ADOPTED, planners)


def against(rows: list[dict]) -> list[str]:
    """The check, then the candidate's rows against the configuration, its wide twin and ``predictive_boxed``."""
    there = measured_there()
    check = {(r["planner"], r["speed"]): r["seeds"] for r in there}
    same = any(row["planner"] == REFERENCE and {str(k): v for k, v in row["seeds"].items()} == check[(REFERENCE, CHECK)]
               for row in rows)  # fmt: skip
    lines = ["", f"The check: `{REFERENCE}` measured here equals its rows in `boxed_many/eval.json` at "
             f"{CHECK:g} m/s: {'yes' if same else 'NO'}."]  # fmt: skip
    ours = {row["planner"] for row in rows if row["planner"] != REFERENCE}
    pool = [row for row in rows if row["planner"] != REFERENCE] + there
    for reference in (CONFIGURATION, CANDIDATE, REFERENCE):
        lines += paired(pool, reference, ours)
    return lines


def train() -> None:
    """The candidate's forecaster, as ``run.sh`` trains the configuration's, into :data:`CANDIDATE_FORECAST`."""
    out = ROOT / CANDIDATE_FORECAST
    command = [sys.executable, "-m", "aenav.forecast.train", *TRAIN, "logger=none", "progress=false",
               f"hydra.run.dir={out}"]  # fmt: skip
    subprocess.run(command, check=True, cwd=ROOT)
    (out / "train.log").unlink(missing_ok=True)


def timings() -> None:
    """``--latency``: the configuration and the candidate, behind the shield, at 1 m/s (one thread)."""
    makers = {f"shield:{CONFIGURATION}": partial(built, f"shield:{CONFIGURATION}[boxed_scale=1]:{FORECAST}"),
              f"shield:{CANDIDATE}, narrow": partial(make, f"shield:{CANDIDATE}, narrow")}  # fmt: skip
    command = "python sota_runs/navigation/levers/narrow_boxed/run.py --latency"
    write_latency(HERE, command, "Latency of the configuration and of the candidate", makers)


run_row = partial(named_row, make)


def main() -> None:
    if sys.argv[1:] == ["train"]:
        train()
        return
    order = [(name, speed) for speed in SPEEDS for name in ROWS if name != REFERENCE or speed == CHECK]
    title = "A sixth of the forecaster and the classical second search: the same success at less batch time?"
    resumable_main(__doc__, __file__, title, order, run_row, shield="rows named shield: are behind the shield of "
                   "the evaluation (`shield:`)", forecast=CANDIDATE_FORECAST, timings=timings, seeds=SEEDS,
                   extra=against)  # fmt: skip


if __name__ == "__main__":
    main()
