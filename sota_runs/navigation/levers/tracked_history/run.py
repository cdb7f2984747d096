"""A classical lever (issue 15): the bound on where obstacles can be, from a longer history. The
``predictive_risk`` planner remembers ``depth`` grids; beyond three, the bound also tests
motion hypotheses against the older ones (:mod:`aenav.shield.tracked`). The question is how much of
the gap to the oracle comes from the three-grid bound's looseness, and what the longer history costs.

    python sota_runs/navigation/levers/tracked_history/run.py   # -> tracked_history/eval.{md,json}

Tuned on training-like episodes: env seeds 7 and 8 (small integers, as training envs use), never the
evaluation suites' seeds nor the MovingAI maps. Every depth runs on the same episodes; one thread. The
bound's size is measured on the obstacles of seed 7's episodes: occupied cells of the bound per
obstacle cell of the truth, k steps ahead, from the 10th step on.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import torch

from aenav.planners import RiskAwarePlanner
from aenav.shield.reachable import reachable
from aenav.shield.tracked import tracked
from aenav.task import NavConfig, NavTask

ROWS = ((3, None, False), (8, 8, False), (12, 8, False), (8, 12, False), (3, None, True), (8, 8, True))
"""(grids remembered, refinements of the hypothesis boxes, shielded); depth 3 is ``predictive_risk``."""
SPEEDS = (0.5, 1.0)
sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder: the risk lever's episodes and rates
from predictive_risk.run import EPISODES, SEEDS, timed_row, timed_table, write_lever  # noqa: E402


def standing_grids(batch: int, steps: int) -> list[torch.Tensor]:
    """The grids of ``steps`` steps of seed 7's moving-obstacle episodes, the robots standing still."""
    task = NavTask(NavConfig(moving=True), seed=SEEDS[0])
    state = task.reset(batch)
    grids = [state.grid]
    for _ in range(steps):
        state, _ = task.step(state, torch.zeros(batch))
        grids.append(state.grid)
    return grids


def tightness(depth: int, batch: int = 64, steps: int = 30) -> dict[int, dict[str, float]]:
    """Bound cells per true obstacle cell, k = 1, 2, 3 steps ahead: three grids, and ``depth`` grids
    (intersected with the three-grid bound, as the planner uses it)."""
    grids = standing_grids(batch, steps)
    sums = {k: [0.0, 0.0, 0.0] for k in (1, 2, 3)}
    for t in range(10, steps - 3):
        three = reachable(grids[t - 2 : t + 1], (1, 2, 3))
        longer = tracked(grids[t + 1 - depth : t + 1], (1, 2, 3))
        for k in (1, 2, 3):
            truth = (grids[t + k] > 0.5).sum().item()
            sums[k][0] += three[k - 1].sum().item() / truth
            sums[k][1] += (three[k - 1] & longer[k - 1]).sum().item() / truth
            sums[k][2] += 1
    return {k: {"three": round(a / n, 2), "longer": round(b / n, 2)} for k, (a, b, n) in sums.items()}


def main() -> None:
    torch.set_num_threads(1)
    out = Path(__file__).parent
    rows, started = [], time.time()
    for speed in SPEEDS:
        for depth, levels, shielded in ROWS:
            planner = RiskAwarePlanner(depth=depth)
            if levels is not None:
                planner.history.levels = levels
            name = f"predictive_risk(depth={depth}" + (f", levels={levels})" if levels else ")")
            rows.append(timed_row(name, planner, shielded, speed))
    size = tightness(8)
    command = "python sota_runs/navigation/levers/tracked_history/run.py"
    result = {"command": command, "episodes": EPISODES, "rows": rows, "bound_cells_per_obstacle": size}
    lines = [
        *timed_table(command, time.time() - started, rows),
        "",
        f"Bound cells per true obstacle cell, k steps ahead (v_max = 1 m/s, seed {SEEDS[0]}, 64 maps, steps 10-26):",
        "",
        "| k | three grids | 8 grids |",
        "| ---: | ---: | ---: |",
        *(f"| {k} | {v['three']:.2f} | {v['longer']:.2f} |" for k, v in size.items()),
    ]
    write_lever(out, "The predictive planner with a longer history behind its bound", result, lines)
    print(f"wrote {out / 'eval.md'}", file=sys.stderr)


if __name__ == "__main__":
    main()
