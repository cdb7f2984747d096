"""How accurate the forecast is where it would be trusted: at the decisions where the bound boxes a robot in.

``levers/longer_forecast/`` and ``levers/fallback_low/``: handed the true future, the fallback (where the bound boxes
a robot in, search again against the bound's cells forecast above a threshold) is +0.63 points at 1 m/s, and with the
learned forecast it loses at every threshold tried. The held-out recall of ``metrics.json`` is over every occupied
cell of a map; what the fallback needs is recall of the cells that obstacles will occupy inside the bound, around the
robot, at exactly those decisions, while leaving out as much of the rest of the bound as it can. This measures that,
passively: the configuration (bare; its decisions are its own, the true future is only read) on training-like
episodes (env seeds 7 and 8, 1,000 each at 1 m/s; never the evaluation suites nor the MovingAI maps), with the
configuration's forecaster and ``longer_forecast/``'s 48,000-update one. At each boxed-in decision (those of an
episode's first three grids, whose bound has no tracks yet, apart) and each step ahead k, within the search's reach
of the robot: the bound's cells, the cells obstacles truly occupy k steps later
(all inside the bound, which is sound, but the robot's own cell one step ahead: the bound frees it, as the robot
must leave it, and an obstacle entering it is a collision no heading escapes), and, per threshold, the share of
those the forecast flags (recall), the share of the bound's cells it flags, and the share of decisions where it
flags every one (a fallback that trusts the forecast can be wrong only where it misses one).

    python sota_runs/navigation/levers/boxed_accuracy/run.py [--jobs 2]   # -> boxed_accuracy/eval.{md,json}
    python sota_runs/navigation/levers/boxed_accuracy/run.py --forecaster mine=PATH --out DIR   # a new forecaster

The second form scores any ``forecast.pt`` the same way: the gate for a forecaster meant as a constraint, before
any success row.
"""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import torch

from aenav.evaluation.rollout import rollout
from aenav.forecast import load_forecaster
from aenav.planners.forecast import ForecastPlanner
from aenav.planners.predictive import boxed_rows
from aenav.shield.history import reach_in_cells
from aenav.task import NavConfig, NavState, NavTask

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))  # the levers' folder
from forecast.run import true_future  # noqa: E402

SEEDS = (7, 8)
EPISODES = 1000
SPEED = 1.0
THRESHOLDS = (0.01, 0.003, 0.001)
PHASES = ("the first three grids", "later")
"""The boxed-in decisions apart: until a fourth grid the bound is the three-grid one alone (no tracks yet), then the
tracked one."""
FORECASTERS = {"6,000 updates (the configuration's)": "sota_runs/navigation/final/forecast/seed0",
               "48,000 updates": "sota_runs/navigation/levers/longer_forecast/updates_48000"}  # fmt: skip


class Recorded(ForecastPlanner):
    """The configuration, deciding as ever, that reads the true future (privileged) only to score its forecast at
    the decisions where the bound boxes a robot in."""

    privileged = True

    def __init__(self, forecaster, **kwargs) -> None:
        super().__init__(forecaster, **kwargs)
        self.totals: dict[str, dict[str, float]] = {phase: {} for phase in PHASES}

    def act_privileged(self, state: NavState, config: NavConfig) -> torch.Tensor:
        self._truth = true_future(state, config, self.horizon) > 0.5  # [B, horizon, N, N]
        return self.act(state.grid, state.position, state.target)

    def _boxed_in(self, task, position, target, blocked, cost, penalty, heading, survived, moving) -> None:
        super()._boxed_in(task, position, target, blocked, cost, penalty, heading, survived, moving)
        rows = boxed_rows(moving, survived, len(blocked))
        if rows.numel() == 0:
            return
        n, cell = blocked[0].shape[-1], task.config.cell_size
        reach = reach_in_cells(self.horizon, self.step_size, cell)
        centre = (position[rows] / cell).floor().long().clamp(0, n - 1).flip(-1)  # (row, column)
        index = torch.arange(n)
        near = ((index[None, :, None] - centre[:, 0, None, None]).abs() <= reach) & (
            (index[None, None, :] - centre[:, 1, None, None]).abs() <= reach
        )  # [R, N, N]
        own = (index[None, :, None] == centre[:, 0, None, None]) & (index[None, None, :] == centre[:, 1, None, None])
        totals = self.totals[PHASES[0] if len(self.history.frames) <= 3 else PHASES[1]]

        def add(key: str, value) -> None:
            totals[key] = totals.get(key, 0.0) + float(value)

        add("decisions", rows.numel())
        for k, bound in enumerate(blocked):
            inside = (bound[rows] > 0.5) & near
            truth = self._truth[rows, k] & near
            forecast = self._ahead[rows, k]
            add(f"k{k + 1}_bound", inside.sum())
            add(f"k{k + 1}_truth", truth.sum())
            freed = own if k == 0 else torch.zeros_like(own)  # the first bound frees the robot's cell
            add(f"k{k + 1}_truth_outside_bound", (truth & ~inside & ~freed).sum())
            add(f"k{k + 1}_truth_in_own_cell", (truth & freed).sum())
            for tau in THRESHOLDS:
                flagged = forecast > tau
                add(f"k{k + 1}_{tau:g}_truth_flagged", (truth & flagged).sum())
                add(f"k{k + 1}_{tau:g}_bound_flagged", (inside & flagged).sum())
                add(f"k{k + 1}_{tau:g}_all_flagged", (truth & ~flagged).flatten(1).any(1).logical_not().sum())


def measure(name: str, path: str) -> dict:
    """One forecaster's totals over every seed's episodes (one process and thread)."""
    torch.set_num_threads(1)
    planner = Recorded(load_forecaster(path))
    success = {}
    for seed in SEEDS:
        episodes = rollout(NavTask(NavConfig(moving=True, v_max=SPEED), seed=seed), planner, EPISODES,
                           record_obstacles=False)  # fmt: skip
        success[seed] = episodes.rates()["success"]
    return {"forecaster": name, "success": success, "totals": planner.totals}


def table(rows: list[dict]) -> list[str]:
    columns = ["forecaster", "decisions", "boxed-in decisions", "step k", "bound cells per decision", "truly occupied",
               "in the robot's cell (freed)", "outside the bound",
               *(f"τ = {t:g}: recall / bound flagged / decisions with every one flagged"
                 for t in THRESHOLDS)]  # fmt: skip
    lines = ["| " + " | ".join(columns) + " |", "| --- | --- |" + " ---: |" * (len(columns) - 2)]
    for row, phase in ((row, phase) for row in rows for phase in PHASES):
        t = row["totals"][phase]
        d = t.get("decisions", 0)
        for k in range(1, 4) if d else ():
            cells = [f"{100 * t[f'k{k}_{tau:g}_truth_flagged'] / t[f'k{k}_truth']:.1f}% / "
                     f"{100 * t[f'k{k}_{tau:g}_bound_flagged'] / t[f'k{k}_bound']:.1f}% / "
                     f"{100 * t[f'k{k}_{tau:g}_all_flagged'] / d:.1f}%" for tau in THRESHOLDS]  # fmt: skip
            first = [row["forecaster"], phase, f"{int(d):,}", str(k), f"{t[f'k{k}_bound'] / d:.1f}",
                     f"{t[f'k{k}_truth'] / d:.2f}", str(int(t[f"k{k}_truth_in_own_cell"])),
                     str(int(t[f"k{k}_truth_outside_bound"]))]  # fmt: skip
            lines.append("| " + " | ".join(first + cells) + " |")
    return lines


def parse() -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--jobs", type=int, default=1, help="forecasters measured at once, one process and thread each")
    parser.add_argument("--forecaster", action="append", metavar="LABEL=PATH",
                        help="score this forecast.pt (or its run dir), not the committed two; repeatable")  # fmt: skip
    parser.add_argument("--out", type=Path, default=HERE, help="folder of eval.{md,json} (default: this lever's)")
    args = parser.parse_args()
    if args.jobs < 1:
        parser.error(f"--jobs must be ≥ 1, got {args.jobs}")
    chosen = {}
    for given in args.forecaster or []:
        label, _, path = given.partition("=")
        if not label or not path:
            parser.error(f"--forecaster is LABEL=PATH, got {given!r}")
        if not Path(path).exists():
            parser.error(f"--forecaster {given!r}: no such file or folder {path!r}")
        chosen[label] = path
    args.forecasters = chosen or FORECASTERS
    return args


def main() -> None:
    args = parse()
    with ProcessPoolExecutor(args.jobs) as pool:
        rows = list(pool.map(measure, args.forecasters, args.forecasters.values()))
    command = (
        "python sota_runs/navigation/levers/boxed_accuracy/run.py"
        + "".join(f" --forecaster {label}={path}" for label, path in args.forecasters.items() if args.forecaster)
        + ("" if args.out == HERE else f" --out {args.out}")
    )
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "eval.json").write_text(json.dumps({"command": command, "episodes": EPISODES, "seeds": list(SEEDS),
                                                "speed": SPEED, "rows": rows}, indent=1))  # fmt: skip
    success = "; ".join(f"{r['forecaster']}: " + ", ".join(f"seed {s} {100 * v:.1f}%" for s, v in r["success"].items())
                        for r in rows)  # fmt: skip
    lines = [f"# {__doc__.splitlines()[0]}", "",
             f"`{command}` (torch {torch.__version__}, one thread per forecaster). The configuration bare at "
             f"{SPEED:g} m/s, env seeds {', '.join(map(str, SEEDS))} ({EPISODES} episodes each; success {success}); "
             "decisions: those of the first three grids of an episode (the three-grid bound alone) apart from the "
             "later ones (the tracked bound). Cells within the search's reach of the robot; per decision: summed over "
             "the boxed-in decisions, divided by their count.", "", *table(rows)]  # fmt: skip
    (args.out / "eval.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out / 'eval.md'}", file=sys.stderr)


if __name__ == "__main__":
    main()
