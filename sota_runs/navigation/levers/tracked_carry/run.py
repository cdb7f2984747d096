"""A classical lever (issue 15): the tracked bound's motion hypotheses carried from grid to grid.
``predictive_tracked`` refines every obstacle's hypothesis box eight times at every grid, from scratch
(:mod:`aenav.shield.tracked`), which is most of its cost. With ``carry=True`` a source whose obstacles
were all tracked on the grid before starts from their hulls moved a step on and is refined
``prior_levels`` times; the others start from scratch, as before. Both bounds are sound; the question
is what the carried one gains in speed and loses (or gains: it remembers frames beyond the history)
in success.

    python sota_runs/navigation/levers/tracked_carry/run.py   # -> tracked_carry/eval.{md,json}

Tuned on training-like episodes: env seeds 7 and 8 (small integers, as training envs use), never the
evaluation suites' seeds nor the MovingAI maps. Every row runs on the same episodes; one thread. The
bound's size is measured on the obstacles of seed 7's episodes (robots standing still at random
places): occupied cells of the bound per true obstacle cell near the robots, k steps ahead, from the
10th step on. Latency is ``aenav.evaluation.metrics.latency`` at 1 m/s, one thread.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import torch

from aenav.evaluation.metrics import latency
from aenav.planners import TrackedPlanner
from aenav.shield.history import GridHistory
from aenav.task import NavConfig

ROWS = ((False, None, False), (True, 2, False), (True, 1, False), (False, None, True), (True, 2, True))
"""(carry, refinements of a carried hull, shielded); the first is the committed ``predictive_tracked``."""
SPEEDS = (0.5, 1.0)
sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder: the risk lever's episodes and rates
from predictive_risk.run import EPISODES, SEEDS, timed_row, timed_table, write_lever  # noqa: E402
from tracked_history.run import standing_grids  # noqa: E402


def planner(carry: bool, prior_levels: int | None) -> TrackedPlanner:
    out = TrackedPlanner(carry=carry, track_bins=None)
    if prior_levels is not None:
        out.history.prior_levels = prior_levels
    return out


def name(carry: bool, prior_levels: int | None) -> str:
    return f"predictive_tracked(carry, prior_levels={prior_levels})" if carry else "predictive_tracked"


def tightness(rows, batch: int = 64, steps: int = 30, reach: int = 4) -> dict[str, dict[int, float]]:
    """Bound cells per true obstacle cell within ``reach`` cells of robots standing at random places."""
    grids = standing_grids(batch, steps)
    position = torch.rand(batch, 2, generator=torch.Generator().manual_seed(0)) * 4
    centre = (position / 0.1).floor().long().flip(-1)
    cells = torch.arange(40)
    near = (cells - centre[:, :1]).abs()[:, :, None].maximum((cells - centre[:, 1:]).abs()[:, None, :]) <= reach
    out = {}
    for carry, prior_levels, _ in rows:
        history = GridHistory(depth=8, carry=carry)
        if prior_levels is not None:
            history.prior_levels = prior_levels
        sums = {k: [0.0, 0] for k in (1, 2, 3)}
        for t, grid in enumerate(grids[:-3]):
            history.update(grid)
            bounds = history.bounds_around(position, (1, 2, 3), cell_size=0.1, reach=reach, exempt_own_cell=False)
            if t < 10:
                continue
            for k in (1, 2, 3):
                sums[k][0] += bounds[k - 1].sum().item() / ((grids[t + k] > 0.5) & near).sum().item()
                sums[k][1] += 1
        out[name(carry, prior_levels)] = {k: round(a / n, 2) for k, (a, n) in sums.items()}
    return out


def main() -> None:
    torch.set_num_threads(1)
    out = Path(__file__).parent
    rows, started = [], time.time()
    for speed in SPEEDS:
        for carry, prior_levels, shielded in ROWS:
            rows.append(timed_row(name(carry, prior_levels), planner(carry, prior_levels), shielded, speed))
    bare = [row for row in ROWS if not row[2]]
    size = tightness(bare)
    timing = {name(c, p): latency(planner(c, p), NavConfig(moving=True), calls=200) for c, p, _ in bare}
    command = "python sota_runs/navigation/levers/tracked_carry/run.py"
    result = {"command": command, "episodes": EPISODES, "rows": rows, "bound_cells_per_obstacle": size,
              "latency": timing}  # fmt: skip
    lines = [
        *timed_table(command, time.time() - started, rows),
        "",
        f"Bound cells per true obstacle cell near the robots, k steps ahead (v_max = 1 m/s, seed {SEEDS[0]}, "
        "64 maps, steps 10-26):",
        "",
        "| planner | k = 1 | k = 2 | k = 3 |",
        "| --- | ---: | ---: | ---: |",
        *(f"| {row} | " + " | ".join(f"{v[k]:.2f}" for k in (1, 2, 3)) + " |" for row, v in size.items()),
        "",
        "Latency at 1 m/s (`aenav.evaluation.metrics.latency`, one thread, 200 one-robot calls; this shared machine):",
        "",
        "| planner | one robot p50 (ms) | one robot p99 (ms) | per robot at B = 1024 (µs) |",
        "| --- | ---: | ---: | ---: |",
        *(
            f"| {row} | {v['one_robot_p50_ms']:.1f} | {v['one_robot_p99_ms']:.1f} | {v['per_robot_at_1024_us']:.0f} |"
            for row, v in timing.items()
        ),
    ]
    write_lever(out, "The tracked bound's hypotheses carried from grid to grid", result, lines)
    print(f"wrote {out / 'eval.md'}", file=sys.stderr)


if __name__ == "__main__":
    main()
