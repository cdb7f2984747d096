"""A lever for the tracked planners on maps that stay (issue 15's latency on static maps): how deep to search there.

Where a robot's grid has settled, the planners search the grid itself, the octile distance field as the
cost-to-go and its next cell as one more heading: the field routes around every wall, so the space-time
search's three steps may be more than such a robot needs, and they are most of its decision time
(``sota_runs/benchmarks/parts/``). ``PredictivePlanner(static_horizon=h)`` searches settled robots ``h`` steps
deep; the robots whose obstacles move keep the whole search (``tests/planners/test_predictive_oracle.py``).

    python sota_runs/navigation/levers/static_horizon/run.py [--jobs 2]   # -> static_horizon/eval.{md,json}
    python sota_runs/navigation/levers/static_horizon/run.py --latency    # -> static_horizon/latency.{md,json}

Tuned on training-like episodes: env seeds 7 and 8 on the generators' maps (the paper's scatter, rooms and
mazes: ``env.map_kind``), never the evaluation suites' seeds nor the MovingAI maps. Every row meets the same
episodes, one thread per row, ``--jobs`` rows at a time; bare and behind the shield (``SafetyShield``'s
default, the help of the reports). ``--latency`` times each row alone on the paper's static maps.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import torch

from aenav.evaluation.metrics import episode_metrics
from aenav.evaluation.rollout import rollout
from aenav.planners import TrackedPlanner
from aenav.planners.forecast import ForecastPlanner
from aenav.shield import SafetyShield
from aenav.task import NavConfig, NavTask

FORECAST = "sota_runs/navigation/forecast_ablation/11_wide_forecaster"  # the forecaster of its time
KINDS = ("predictive_tracked", "forecast")
HORIZONS = (3, 2, 1)  # 3: the planners' search everywhere (static_horizon=None)
MAPS = ("scatter", "rooms", "mazes")
SEEDS = (7, 8)
EPISODES = 1000
sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder
from predictive_risk.run import parse_jobs, run_side_by_side, write_latency, write_lever  # noqa: E402

ROWS = {f"{kind}(static_horizon={h}){'+shield' * shielded}": (kind, h, shielded)
        for kind in KINDS for h in HORIZONS for shielded in (False, True)}  # fmt: skip


def make(name: str):
    kind, horizon, shielded = ROWS[name]
    planner = (ForecastPlanner.load(FORECAST, static_horizon=horizon, boxed_scale=1.0) if kind == "forecast"
               else TrackedPlanner(static_horizon=horizon))  # fmt: skip
    return SafetyShield(planner) if shielded else planner


def run_row(name: str, kind: str) -> dict:
    """One row on one map kind: every seed's episodes, in a worker of its own (one thread)."""
    torch.set_num_threads(1)
    clock, seeds = time.time(), {}
    for seed in SEEDS:
        config = NavConfig(map_kind=kind)
        metrics = episode_metrics(rollout(NavTask(config, seed=seed), make(name), EPISODES), config)
        seeds[seed] = {k: metrics[k] for k in ("success", "collision", "truncated", "path_ratio_median")}
    print(name, kind, {s: r["success"] for s, r in seeds.items()}, flush=True)
    return {"planner": name, "maps": kind, "seeds": seeds, "seconds": round(time.time() - clock)}


def line(row: dict) -> str:
    cells = [f"{100 * r['success']:.1f} ({100 * r['collision']:.1f}) · {r['path_ratio_median']:.3f}"
             for r in row["seeds"].values()]  # fmt: skip
    mean = 100 * sum(r["success"] for r in row["seeds"].values()) / len(row["seeds"])
    return f"| {row['planner']} | {row['maps']} | " + " | ".join(cells) + f" | {mean:.1f} | {row['seconds']} |"


def main() -> None:
    out = Path(__file__).resolve().parent
    command = f"python {(out / 'run.py').relative_to(out.parents[3])}"
    title = "How deep the tracked planners search where the map stays"
    if "--latency" in sys.argv[1:]:
        makers = {name: (lambda name=name: make(name)) for name in ROWS}
        write_latency(out, f"{command} --latency", title, makers, NavConfig())
        return
    jobs, order, done = parse_jobs(__doc__), [(name, kind) for kind in MAPS for name in ROWS], {}
    started = time.time()

    def each(key: tuple, row: dict) -> None:
        done[key] = row
        rows = [done[k] for k in order if k in done]
        lines = [
            f"`{command} --jobs {jobs}` (torch {torch.__version__}, one thread per row, {jobs} row(s) at a time, "
            f"{time.time() - started:.0f} s on a shared machine). {EPISODES} episodes per env seed "
            f"({', '.join(map(str, SEEDS))}: "
            "training-like seeds on the generators' maps, not the evaluation suites nor the MovingAI maps), the same "
            f"episodes for every row; `+shield`: behind `SafetyShield`'s default. Forecaster `{FORECAST}/forecast.pt`. "
            "Per seed: success (collision) in % · median path ratio against the octile reference; the mean success; "
            "seconds for both seeds.",
            "",
            "| planner | maps | " + " | ".join(f"seed {s}" for s in SEEDS) + " | mean success | seconds |",
            "| --- | --- | " + " | ".join("---:" for _ in SEEDS) + " | ---: | ---: |",
            *map(line, rows),
        ]
        write_lever(out, title, {"command": command, "episodes": EPISODES, "forecast": FORECAST, "rows": rows}, lines)

    run_side_by_side(run_row, order, jobs, each)
    print(f"wrote {out / 'eval.md'}", file=sys.stderr)


if __name__ == "__main__":
    main()
