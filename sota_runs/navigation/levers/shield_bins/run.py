"""A classical lever (issue 15): the shield with the planner's own bound, kept per velocity bin.

``levers/tracked_bins/`` showed that the binned bound (:mod:`aenav.shield.binned`) lifts both tracked
planners alone at 1 m/s, and that behind the committed shield (one hull per source) they keep less of
it: the shield turns steps that the finer bound proved safe. Here the shield tracks with the same bins
(``SafetyShield(track_bins=8)``), so around a binned planner it takes the planner's own tracks
(:attr:`aenav.shield.history.GridHistory.peer`); and, so that every contender's help is known, A* is
measured behind either shield. The binned tracker is the one of this commit: a source from scratch
keeps one hull until its last level (``tracked_bins/`` binned all eight).

    python sota_runs/navigation/levers/shield_bins/run.py [--jobs 2]   # -> shield_bins/eval.{md,json}
    python sota_runs/navigation/levers/shield_bins/run.py --latency    # -> shield_bins/latency.{md,json}

``--latency``: the binned rows' ``aenav.evaluation.metrics.latency`` at 1 m/s (one thread, 200
one-robot calls), alone and behind either shield, run alone on the machine.

Tuned on training-like episodes: env seeds 7 and 8, never the evaluation suites' seeds nor the MovingAI
maps; every row on the same episodes, one thread per row, ``--jobs`` rows at a time. A run that stops
keeps its rows in ``eval.json`` and the next one measures only the rest.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import torch

from aenav.evaluation.metrics import latency
from aenav.planners import AStarPlanner, TrackedPlanner
from aenav.planners.forecast import ForecastPlanner
from aenav.shield import SafetyShield
from aenav.task import NavConfig

SPEEDS = (0.5, 1.0)
BINS = 8
FORECAST = "sota_runs/navigation/final/forecast/seed0"
SHIELD = ("`+shield` is the committed shield (`SafetyShield()`, one hull per source), "
          f"`+shield(track_bins={BINS})` the same shield with the binned bound")  # fmt: skip
sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder: the risk lever's episodes and rates
from predictive_risk.run import parse_jobs, run_resumable, timed_row  # noqa: E402

ROWS = {  # name: (planner, the planner's velocity bins, the shield's: None = one hull, False = no shield)
    f"predictive_tracked(track_bins={BINS})": ("tracked", BINS, False),
    f"forecast(track_bins={BINS})": ("forecast", BINS, False),
    f"predictive_tracked(track_bins={BINS})+shield": ("tracked", BINS, None),
    f"forecast(track_bins={BINS})+shield": ("forecast", BINS, None),
    f"predictive_tracked(track_bins={BINS})+shield(track_bins={BINS})": ("tracked", BINS, BINS),
    f"forecast(track_bins={BINS})+shield(track_bins={BINS})": ("forecast", BINS, BINS),
    "astar+shield": ("astar", None, None),
    f"astar+shield(track_bins={BINS})": ("astar", None, BINS),
}


def make(name: str):
    """A row's policy: the planner (``forecast``: seed 0), behind the shield it names."""
    kind, bins, shield = ROWS[name]
    if kind == "astar":
        planner = AStarPlanner()
    elif kind == "tracked":
        planner = TrackedPlanner(track_bins=bins)
    else:
        planner = ForecastPlanner.load(FORECAST, track_bins=bins)
    return planner if shield is False else SafetyShield(planner, track_bins=shield)


def run_row(name: str, speed: float) -> dict:
    """One row, in a worker of its own (one thread)."""
    torch.set_num_threads(1)
    return timed_row(name, make(name), False, speed) | {"planner": name}


def timings() -> None:
    """``--latency``: the binned rows' latency at 1 m/s, one thread."""
    torch.set_num_threads(1)
    out, rows = Path(__file__).parent, {}
    for name, (kind, _, _) in ROWS.items():
        if kind != "astar":
            rows[name] = latency(make(name), NavConfig(moving=True), calls=200)
            print(name, rows[name], flush=True)
    command = "python sota_runs/navigation/levers/shield_bins/run.py --latency"
    (out / "latency.json").write_text(json.dumps({"command": command, "rows": rows}, indent=1))
    lines = ["# Latency of the binned bound, alone and behind either shield", "",
             f"`{command}` (torch {torch.__version__}, one thread; `aenav.evaluation.metrics.latency` at 1 m/s, "
             "200 one-robot calls; nothing else running on this shared 2-core machine).", "",
             "| policy | one robot p50 (ms) | one robot p99 (ms) | per robot at B = 1024 (µs) |",
             "| --- | ---: | ---: | ---: |",
             *(f"| {name} | {v['one_robot_p50_ms']:.2f} | {v['one_robot_p99_ms']:.2f} | "
               f"{v['per_robot_at_1024_us']:.0f} |" for name, v in rows.items())]  # fmt: skip
    (out / "latency.md").write_text("\n".join(lines) + "\n")


def main() -> None:
    if "--latency" in sys.argv[1:]:
        timings()
        return
    jobs = parse_jobs(__doc__)
    out = Path(__file__).parent
    command = "python sota_runs/navigation/levers/shield_bins/run.py"
    order = [(name, speed) for speed in reversed(SPEEDS) for name in ROWS]
    note = f"Forecaster `{FORECAST}/forecast.pt`; {jobs} row(s) at a time. "
    title = "The shield with the planner's own bound, per velocity bin"
    run_resumable(out, command, title, order, run_row, jobs, note=note, shield=SHIELD, forecast=FORECAST)
    print(f"wrote {out / 'eval.md'}", file=sys.stderr)


if __name__ == "__main__":
    main()
