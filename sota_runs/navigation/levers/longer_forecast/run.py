"""The configuration's forecaster trained four and eight times longer: does a more accurate forecast lift success?

The levers so far say that what is left at 1 m/s is the forecast's accuracy (``levers/README.md``: the fallback is
well ahead handed the true future and behind with the learned one; ``levers/boxed_many/``: the true future in the
second search +0.40), and the ablation's 1,500-update row is behind the configuration's 6,000 at 1 m/s. The
configuration's narrow network trains 6,000 updates in about 4 minutes on one thread, far under the 30-minute
budget that fixed that count for the former, wider one. Here the same network, recipe and seed (``run.sh``'s
``train_forecaster``) trains 24,000 and 48,000 updates (``run.py train``; the learning rate decays over whichever
count), and each takes the configuration's place, bare and behind the evaluation's shield, on ``narrow_boxed/``'s
episodes (env seeds 7–16, 1,000 each, at 1 and 0.5 m/s: training-like, never the evaluation suites nor the MovingAI
maps), paired seed by seed with the configuration's rows measured there (its forecaster, ``final/forecast/seed0``,
is ``narrow_boxed/forecaster`` bit for bit). The network is the same, so the decision time is too.

    python sota_runs/navigation/levers/longer_forecast/run.py train      # -> longer_forecast/updates_*/
    python sota_runs/navigation/levers/longer_forecast/run.py [--jobs 2]  # -> longer_forecast/eval.{md,json}

Criterion, fixed before the run: a count replaces the configuration's 6,000 where, at 1 m/s behind the shield, it
is ahead of the configuration by more than two standard errors, and nowhere behind it (bare or shielded, at either
speed) by more than two. The 0.5 m/s rows (:data:`SLOW`) are run for a count that meets the 1 m/s half.

Added after the first row (24,000 updates, bare, 1 m/s: level with the configuration): the forecast as a
constraint, not a ranking, the question the better forecast was for. ``forecast[fallback=0.01]`` searches again,
where the bound boxes a robot in, against the bound's cells forecast above 0.01 (``levers/forecast/``'s threshold
closest to its reference at 1 m/s), with the configuration's forecaster and with the 48,000-update one, bare, at
1 m/s. And the ceilings of both uses, on the same episodes (privileged): the true grids of the next steps
(obstacles rolled forward) in place of the forecast, as the ranking at every decision and as the fallback's
constraint.
"""

from __future__ import annotations

import json
import subprocess
import sys
from functools import partial
from pathlib import Path

from aenav.evaluation.policies import load_policy
from aenav.forecast import load_forecaster

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[3]
sys.path.insert(0, str(HERE.parent))  # the levers' folder
from boxed_many.run import SEEDS, SPEEDS  # noqa: E402
from forecast.run import TruthRanked  # noqa: E402
from narrow_boxed.run import against_adopted  # noqa: E402
from predictive_risk.run import named_row, resumable_main  # noqa: E402

UPDATES = (24_000, 48_000)
CONFIGURATION_UPDATES = 6_000
TRAIN = ["forecast.seed=0", "forecast.speed_mix=4", "forecast.channels=16", "forecast.dilations=[1,2,3,4]"]
"""The configuration's training (``sota_runs/navigation/run.sh``'s ``train_forecaster``) but for its update count."""
CONFIGURATION_FORECAST = "sota_runs/navigation/final/forecast/seed0"


def forecaster(updates: int) -> str:
    return f"sota_runs/navigation/levers/longer_forecast/updates_{updates}"


FALLBACK = "forecast[fallback=0.01]"


def rows(updates: int, folder: str) -> dict[str, str]:
    """The configuration with the forecaster of ``folder`` (trained ``updates`` times), bare and shielded; the
    fallback, bare, except for the 24,000-update forecaster."""
    named = {f"{shield}forecast, {updates:,} updates": f"{shield}forecast:{folder}" for shield in ("", "shield:")}
    fallback = {f"{FALLBACK}, {updates:,} updates": f"{FALLBACK}:{folder}"}
    if updates == CONFIGURATION_UPDATES:  # the configuration's own rows are narrow_boxed/'s
        return fallback
    return named | (fallback if updates == UPDATES[-1] else {})


ROWS = rows(UPDATES[0], forecaster(UPDATES[0])) | rows(CONFIGURATION_UPDATES, CONFIGURATION_FORECAST)
ROWS |= rows(UPDATES[-1], forecaster(UPDATES[-1]))
TRUTH = {"truth-ranked *(privileged)*": {}, "truth-ranked[fallback=0.01] *(privileged)*": {"fallback": 0.01}}
"""The privileged rows: the configuration (its forecaster loaded for its settings alone) reading the true future."""
ROWS |= dict.fromkeys(TRUTH, CONFIGURATION_FORECAST)
"""Row name -> its policy spec (``aenav evaluate --policy``'s: the configuration with this forecaster; the true
future's rows: their forecaster's folder)."""
SLOW: tuple[str, ...] = ()
"""The rows measured at 0.5 m/s too: those of a count that meets the criterion's 1 m/s half."""


def make(name: str):
    if name in TRUTH:
        return TruthRanked(load_forecaster(ROWS[name]), **TRUTH[name])
    return load_policy(ROWS[name])[1]


def accuracy() -> list[str]:
    """The forecasters' held-out losses and recall (their ``metrics.json``), the configuration's first."""
    runs = {CONFIGURATION_UPDATES: ROOT / CONFIGURATION_FORECAST} | {u: ROOT / forecaster(u) for u in UPDATES}
    lines = ["", "Held-out accuracy (each forecaster's `metrics.json`: `forecast.eval_seed`'s sequences; recall: the "
             "share of the cells obstacles occupy one step later that the forecast flags above the threshold, in "
             "brackets the cells it flags per such cell):", "",
             "| updates | wall (s) | BCE 1 step, 0.5 / 1 m/s | BCE 3 steps, 0.5 / 1 m/s | recall > 0.1, 1 m/s | "
             "recall > 0.3, 1 m/s |", "| ---: | ---: | --- | --- | --- | --- |"]  # fmt: skip
    for updates, run in runs.items():
        path = run / "metrics.json"
        if not path.exists():
            continue
        m = json.loads(path.read_text())
        recall = [f"{100 * m[f'recall{t}_v1_k1']:.1f}% ({m[f'flagged{t}_v1_k1']:.2f})" for t in (10, 30)]
        lines.append(f"| {updates:,} | {m['wall_s']:.0f} | {m['bce_v0.5_k1']:.4f} / {m['bce_v1_k1']:.4f} | "
                     f"{m['bce_v0.5_k3']:.4f} / {m['bce_v1_k3']:.4f} | {recall[0]} | {recall[1]} |")  # fmt: skip
    return lines


def against(rows: list[dict]) -> list[str]:
    """The forecasters' accuracy, then each row against the configuration with the same help, on the same episodes."""
    return accuracy() + against_adopted(rows, set(ROWS))


def train() -> None:
    """Each count's forecaster, as ``run.sh`` trains the configuration's, into :func:`forecaster`'s folder."""
    for updates in UPDATES:
        out = ROOT / forecaster(updates)
        if (out / "forecast.pt").exists():
            continue
        command = [sys.executable, "-m", "aenav.forecast.train", *TRAIN, f"forecast.updates={updates}", "logger=none",
                   "progress=false", f"hydra.run.dir={out}"]  # fmt: skip
        subprocess.run(command, check=True, cwd=ROOT)
        (out / "train.log").unlink(missing_ok=True)


run_row = partial(named_row, make)


def main() -> None:
    if sys.argv[1:] == ["train"]:
        train()
        return
    order = [(name, speed) for speed in SPEEDS for name in ROWS if speed == max(SPEEDS) or name in SLOW]
    title = "The configuration's forecaster trained longer: does a more accurate forecast lift success?"
    resumable_main(__doc__, __file__, title, order, run_row, shield="rows named shield: are behind the shield of "
                   "the evaluation (`shield:`)", forecast="sota_runs/navigation/levers/longer_forecast/updates_*",
                   seeds=SEEDS, extra=against)  # fmt: skip


if __name__ == "__main__":
    main()
