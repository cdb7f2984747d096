"""A learned lever (issue 15): the tracked planner ranking its search's nodes by a learned forecast
of the obstacles (:class:`aenav.planners.forecast.ForecastPlanner`, weight w metres per unit of
forecast probability that a node's cell is occupied when the next step leaves it). The sound bound
still decides which branches survive, so the question is whether a better guess among the steps it
cannot prove safe avoids the collisions that remain at 1 m/s.

    python sota_runs/navigation/levers/forecast/run.py [FORECAST_PT]              # -> forecast/eval.{md,json}
    python sota_runs/navigation/levers/forecast/run.py --fallback [FORECAST_PT]   # -> forecast/fallback.{md,json}
    python sota_runs/navigation/levers/forecast/run.py --fallback PT --name NAME [--taus 0.1,0.03] [--sound-steps 0,1]
                                                                      # -> forecast/fallback_NAME.{md,json}

``--fallback``: where no branch survives the search's horizon against the bound, search again
against the likely occupancy (the bound's cells forecast above τ) and take that branch where it
survives deeper (``ForecastPlanner(fallback=τ)``); the truth row's likely occupancy is the true one.
``--sound-steps``: rows for each τ and each count of the fallback's first steps kept out of the whole
bound (``ForecastPlanner(sound_steps=s)``; default 0, the forecast trusted from the next step on).

FORECAST_PT defaults to ``sota_runs/navigation/forecast/seed0/forecast.pt`` (``aenav train-forecast
forecast.seed=0 hydra.run.dir=sota_runs/navigation/forecast/seed0``). Tuned on training-like episodes:
env seeds 7 and 8, never the evaluation suites' seeds nor the MovingAI maps; every row runs on the
same episodes; one thread per speed, the two speeds side by side. The ``truth`` row is privileged:
the same ranking with the true future grids in place of the forecast, the most it can give.
"""

from __future__ import annotations

import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import torch

from aenav.forecast import load_forecaster
from aenav.planners.forecast import ForecastPlanner
from aenav.task import NavConfig, NavState, NavTask
from aenav.task.obstacles import move_obstacles

ROWS = ((0.0, False, None), (2.0, False, None), (4.0, False, None), ("truth", False, None), (0.0, True, None),
        (4.0, True, None))  # fmt: skip
"""(weight, or ``truth``; shielded; fallback). Weight 0 is the ``predictive_tracked`` planner."""
FALLBACK_ROWS = ((0.0, False, None), ("truth", False, 0.5), (2.0, False, 0.1), (2.0, False, 0.3))
SOUND_STEPS: tuple[int, ...] = (0,)
"""``--sound-steps``: the fallback rows' ``sound_steps`` (each τ row once per value)."""
"""``--fallback``: where the bound boxes the robot in, search again against the likely occupancy
(``ForecastPlanner(fallback=τ)``); with the truth, the likely occupancy is the true one."""
SPEEDS = (0.5, 1.0)
sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder: the risk lever's episodes and rates
from predictive_risk.run import EPISODES, timed_row, timed_table  # noqa: E402


def true_future(state: NavState, config: NavConfig, steps: int) -> torch.Tensor:
    """``[B, steps, N, N]``: the grids of the next ``steps`` steps, the obstacles rolled forward (privileged)."""
    task = NavTask(config)
    obstacles, velocities, ahead = state.obstacles, state.velocities, []
    for _ in range(steps):
        obstacles, velocities = move_obstacles(obstacles, velocities, config.dt, config.map_size)
        ahead.append(task.occupancy(obstacles, state.active, state.walls))
    return torch.stack(ahead, 1)


class TruthRanked(ForecastPlanner):
    """Privileged: ranks by the true grids of the next steps (obstacles rolled forward), not a forecast."""

    privileged = True

    def act_privileged(self, state: NavState, config: NavConfig) -> torch.Tensor:
        self._truth = true_future(state, config, self.forecaster.config.horizon)
        return self.act(state.grid, state.position, state.target)

    def ahead(self, history, rows, position):
        return self._truth[rows]


def speed_rows(path: Path, speed: float, specs: tuple, sound_steps: tuple[int, ...] = SOUND_STEPS) -> list[dict]:
    """Every row at one speed (one process per speed, one thread each)."""
    torch.set_num_threads(1)
    forecaster = load_forecaster(path)
    rows = []
    for weight, shielded, fallback in specs:
        if weight == "truth":
            planner = TruthRanked(forecaster, weight=4.0, fallback=fallback, sound_steps=0, static_horizon=3,
                                  boxed_scale=1.0)
            name = "truth-ranked(w=4" + (", fallback)" if fallback else ")") + " *(privileged)*"
            rows.append(timed_row(name, planner, shielded, speed))
            continue
        for steps in sound_steps if fallback else (0,):
            planner = ForecastPlanner(
                forecaster, weight=weight, fallback=fallback, sound_steps=steps, track_bins=None, static_horizon=3,
                boxed_scale=1.0,
            )
            name = "predictive_tracked" if weight == 0 else f"forecast(w={weight:g}"
            name += "" if weight == 0 else (f", fallback={fallback:g}" if fallback else "")
            name += "" if weight == 0 else (f", {steps} sound step{'s' * (steps > 1)})" if steps else ")")
            rows.append(timed_row(name, planner, shielded, speed))
    return rows


def main() -> None:
    out = Path(__file__).parent
    args = sys.argv[1:]
    fallback = "--fallback" in args
    args = [a for a in args if a != "--fallback"]
    name = None
    if "--name" in args:  # another forecaster's tables beside the committed one's: <stem>_<name>.{md,json}
        at = args.index("--name")
        if at + 1 >= len(args) or not args[at + 1].replace("_", "").isalnum():
            raise SystemExit("--name needs a word (letters, digits, _) for the tables' file names")
        name = args[at + 1]
        del args[at : at + 2]
    specs = FALLBACK_ROWS if fallback else ROWS
    if "--taus" in args:  # the fallback's thresholds (default those of FALLBACK_ROWS: 0.1 and 0.3)
        at = args.index("--taus")
        try:
            taus = [float(t) for t in args[at + 1].split(",")]
        except (IndexError, ValueError):
            raise SystemExit("--taus needs comma-separated probabilities, such as 0.1,0.03") from None
        if not fallback or not all(0 < t < 1 for t in taus):
            raise SystemExit(f"--taus goes with --fallback and takes probabilities in (0, 1), got {args[at + 1]!r}")
        specs = FALLBACK_ROWS[:2] + tuple((2.0, False, t) for t in taus)
        del args[at : at + 2]
    sound_steps = SOUND_STEPS
    if "--sound-steps" in args:
        at = args.index("--sound-steps")
        try:
            sound_steps = tuple(int(n) for n in args[at + 1].split(","))
        except (IndexError, ValueError):
            raise SystemExit("--sound-steps needs comma-separated step counts, such as 0,1") from None
        if not fallback or not all(0 <= n < 3 for n in sound_steps):
            raise SystemExit(f"--sound-steps goes with --fallback and takes counts in [0, 3), got {args[at + 1]!r}")
        del args[at : at + 2]
    path = Path(args[0] if args else "sota_runs/navigation/forecast/seed0/forecast.pt")
    forecaster = load_forecaster(path)
    started = time.time()
    with ProcessPoolExecutor(len(SPEEDS)) as pool:
        parts = pool.map(speed_rows, [path] * len(SPEEDS), SPEEDS, [specs] * len(SPEEDS), [sound_steps] * len(SPEEDS))
        rows = [row for part in parts for row in part]
    command = "python sota_runs/navigation/levers/forecast/run.py" + "".join(f" {a}" for a in sys.argv[1:])
    stem = ("fallback" if fallback else "eval") + (f"_{name}" if name else "")
    result = {"command": command, "forecaster": str(path), "forecaster_metrics": forecaster.metrics,
              "episodes": EPISODES, "rows": rows}  # fmt: skip
    (out / f"{stem}.json").write_text(json.dumps(result, indent=1))
    lines = [
        "# The tracked planner searching against the forecast where the bound boxes it in"
        if fallback
        else "# The tracked planner ranking by a learned forecast",
        "",
        *timed_table(command, time.time() - started, rows, note=f"Forecaster `{path}`. "),
    ]
    (out / f"{stem}.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {out / f'{stem}.md'}", file=sys.stderr)


if __name__ == "__main__":
    main()
