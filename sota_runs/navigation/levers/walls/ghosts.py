"""What the collisions among walls are: obstacles that step out of a wall, or ones the robot saw coming.

On generated maps the obstacles pass through the walls, so one can come out of a wall where no grid showed it: no
planner that sees only grids can foresee it, while the oracle, handed the true obstacles, can. For the shielded
classical planner and the shielded configuration on the ``walled`` suite's first episodes: each collision's obstacle
(the nearest to the robot's last step), and whether its cell one step before was a wall's (it stepped out of one).

    python sota_runs/navigation/levers/walls/ghosts.py [--jobs 2]   # -> ghosts.{md,json}
"""

from __future__ import annotations

from pathlib import Path

import torch
from jobs import pool_and_command, write

from aenav.evaluation.policies import load_policy
from aenav.evaluation.rollout import rollout
from aenav.evaluation.suites import make_suites
from aenav.task.outcomes import OUTCOMES

HERE = Path(__file__).resolve().parent
EPISODES = 200
POLICIES = ("shield:predictive_boxed", "shield:forecast:sota_runs/navigation/final/forecast/seed0")


def classify(spec: str) -> list[dict]:
    """Per suite of ``walled``: the collisions of ``spec`` on its first ``EPISODES`` episodes, by where the obstacle hit
    was a step before."""
    torch.set_num_threads(1)
    rows = []
    for suite in make_suites(["walled"]):
        task, config = suite.task, suite.task.config
        state = task.reset(EPISODES)
        walls = state.walls > 0.5
        episodes = rollout(task, load_policy(spec)[1], state=state)
        hits = (episodes.outcome == OUTCOMES.index("collision")).nonzero().squeeze(1)
        out_of_wall = 0
        for b in hits.tolist():
            t = int(episodes.steps[b])  # obstacles[t]: after the obstacles' move of the last step
            active = episodes.active[b]
            now, before = episodes.obstacles[t, b][active], episodes.obstacles[t - 1, b][active]
            robot = (episodes.path[t - 1, b] + episodes.path[t, b]) / 2
            k = torch.linalg.vector_norm(now - robot, dim=-1).argmin()  # the obstacle hit: the nearest to the step
            column, row = (before[k] / config.cell_size).floor().long().clamp(0, config.grid_size - 1).tolist()
            out_of_wall += bool(walls[b, row, column])
        rows.append({"policy": spec, "suite": suite.name, "episodes": EPISODES, "collisions": len(hits),
                     "out_of_a_wall": out_of_wall})  # fmt: skip
    return rows


def main() -> None:
    pool, command = pool_and_command(__doc__, __file__)
    with pool:
        rows = [row for rows in pool.map(classify, POLICIES) for row in rows]
    lines = [f"# {__doc__.splitlines()[0]}", "", f"`{command}` (torch {torch.__version__}): the `walled` suite's first "
             f"{EPISODES} episodes each.", "", "| policy | suite | collisions | of them, out of a wall a step before |",
             "| --- | --- | ---: | ---: |"]  # fmt: skip
    lines += [f"| `{r['policy']}` | {r['suite']} | {r['collisions']} | {r['out_of_a_wall']} |" for r in rows]
    write(HERE, "ghosts", {"command": command, "rows": rows}, lines)


if __name__ == "__main__":
    main()
