"""A learned lever (issue 15): the tracked planner ranking its search's nodes by a learned forecast
of the obstacles (:class:`aenav.planners.forecast.ForecastPlanner`, weight w metres per unit of
forecast probability that a node's cell is occupied when the next step leaves it). The sound bound
still decides which branches survive, so the question is whether a better guess among the steps it
cannot prove safe avoids the collisions that remain at 1 m/s.

    python sota_runs/navigation/levers/forecast/run.py [FORECAST_PT]   # -> forecast/eval.{md,json}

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
from aenav.shield import SafetyShield
from aenav.task import NavConfig, NavState, NavTask
from aenav.task.obstacles import move_obstacles

ROWS = ((0.0, False), (2.0, False), (4.0, False), ("truth", False), (0.0, True), (4.0, True))
"""(weight, or ``truth``; shielded). Weight 0 is the ``predictive_tracked`` planner."""
SPEEDS = (0.5, 1.0)
sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder: the risk lever's episodes and rates
from predictive_risk.run import EPISODES, SEEDS, rates, timed_table  # noqa: E402


class TruthRanked(ForecastPlanner):
    """Privileged: ranks by the true grids of the next steps (obstacles rolled forward), not a forecast."""

    privileged = True

    def act_privileged(self, state: NavState, config: NavConfig) -> torch.Tensor:
        task = NavTask(config)
        obstacles, velocities, ahead = state.obstacles, state.velocities, []
        for _ in range(self.forecaster.config.horizon):
            obstacles, velocities = move_obstacles(obstacles, velocities, config.dt, config.map_size)
            ahead.append(task.occupancy(obstacles, state.active, state.walls))
        self._truth = torch.stack(ahead, 1)
        return self.act(state.grid, state.position, state.target)

    def probabilities(self, history):
        return self._truth


def speed_rows(path: Path, speed: float) -> list[dict]:
    """Every row at one speed (one process per speed, one thread each)."""
    torch.set_num_threads(1)
    forecaster = load_forecaster(path)
    rows = []
    for weight, shielded in ROWS:
        if weight == "truth":
            planner, name = TruthRanked(forecaster, weight=4.0), "truth-ranked(w=4) *(privileged)*"
        else:
            planner = ForecastPlanner(forecaster, weight=weight)
            name = "predictive_tracked" if weight == 0 else f"forecast(w={weight:g})"
        name += "+shield" if shielded else ""
        clock = time.time()
        policy = SafetyShield(planner) if shielded else planner
        per_seed = {seed: rates(policy, speed, seed) for seed in SEEDS}
        rows.append({"planner": name, "speed": speed, "seeds": per_seed, "seconds": round(time.time() - clock)})
        print(name, speed, {s: r["success"] for s, r in per_seed.items()}, flush=True)
    return rows


def main() -> None:
    out = Path(__file__).parent
    path = Path(sys.argv[1] if len(sys.argv) > 1 else "sota_runs/navigation/forecast/seed0/forecast.pt")
    forecaster = load_forecaster(path)
    started = time.time()
    with ProcessPoolExecutor(len(SPEEDS)) as pool:
        rows = [row for part in pool.map(speed_rows, [path] * len(SPEEDS), SPEEDS) for row in part]
    command = "python sota_runs/navigation/levers/forecast/run.py" + (f" {sys.argv[1]}" if len(sys.argv) > 1 else "")
    result = {"command": command, "forecaster": str(path), "forecaster_metrics": forecaster.metrics,
              "episodes": EPISODES, "rows": rows}  # fmt: skip
    (out / "eval.json").write_text(json.dumps(result, indent=1))
    lines = [
        "# The tracked planner ranking by a learned forecast",
        "",
        *timed_table(command, time.time() - started, rows, note=f"Forecaster `{path}`. "),
    ]
    (out / "eval.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {out / 'eval.md'}", file=sys.stderr)


if __name__ == "__main__":
    main()
