"""Where the wall rule takes obstacles for walls: the paper's maps, whose obstacles all move.

``aenav.shield.walls`` takes for walls the cells occupied in every grid of an episode so far, after ``walls`` grids,
in a straight run of four (or joined to one); where a run of eight exists, after 4 grids already (``EARLY_RUN``, on in
every count here). On the paper's maps there are no walls, only obstacles, and a slow one
stays in its cell for many steps: four of them standing in a line would be taken for a wall, and an obstacle taken
for a wall is no longer tracked. Obstacles move whatever the robot does, so every grid of an episode (200 steps)
is the same under any policy, and the count is exact for every planner. Two counts, per obstacle speed v_max:

- training-like episodes (env seeds 7-11, 1,000 each; never the evaluation suites): the episodes and robot-steps
  where some wall is inferred, for ``walls`` = 8, 12 and 16 grids (what chose ``WALL_AFTER``);
- the committed evaluation suites' episodes (``moving`` and ``speeds``, placed in ``--suites`` as the committed
  commands place them) at ``WALL_AFTER``: where none is inferred, every committed figure on them stands as it was.

    python sota_runs/navigation/levers/walls/false_walls.py [--jobs 2]   # -> false_walls.{md,json}
"""

from __future__ import annotations

from pathlib import Path

import torch
from jobs import pool_and_command, write

from aenav.evaluation.suites import make_suites
from aenav.shield.history import GridHistory
from aenav.shield.walls import WALL_AFTER
from aenav.task import NavConfig, NavTask

HERE = Path(__file__).resolve().parent
SEEDS = (7, 8, 9, 10, 11)
EPISODES = 1000
SPEEDS = (0.1, 0.25, 0.5)
AFTERS = (8, 12, 16)
SUITES = (("moving",), ("static", "moving"), ("speeds",))
"""Where the committed commands put the moving suites in ``--suites`` (a suite's episodes depend on its place)."""


def inferred(task: NavTask, afters: tuple[int, ...]) -> dict[int, tuple[int, int]]:
    """Per ``walls`` setting: (episodes, robot-steps) of ``EPISODES`` fresh episodes of ``task`` where some wall is
    inferred, over every grid of ``max_steps`` steps."""
    state = task.reset(EPISODES)
    histories = {a: GridHistory(depth=8, walls=a) for a in afters}
    steps = dict.fromkeys(afters, 0)
    hit = {a: torch.zeros(EPISODES, dtype=torch.bool) for a in afters}
    heading = torch.zeros(EPISODES)  # the robots' headings do not move the obstacles: any will do
    for _ in range(task.config.max_steps + 1):
        for a, history in histories.items():
            history.update(state.grid)
            if history.walls is not None:
                some = history.walls.flatten(1).any(1)
                steps[a] += int(some.sum())
                hit[a] |= some
        state, _ = task.step(state, heading)
    return {a: (int(hit[a].sum()), steps[a]) for a in afters}


def training_like(speed: float) -> dict:
    torch.set_num_threads(1)
    totals = {a: [0, 0] for a in AFTERS}
    for seed in SEEDS:
        for a, (episodes, steps) in inferred(NavTask(NavConfig(moving=True, v_max=speed), seed=seed), AFTERS).items():
            totals[a][0] += episodes
            totals[a][1] += steps
    return {"speed": speed, "walls": {str(a): {"episodes": e, "robot_steps": s} for a, (e, s) in totals.items()}}


def suites(names: tuple[str, ...]) -> list[dict]:
    torch.set_num_threads(1)
    out = []
    for suite in make_suites(list(names)):
        if suite.task.config.moving:
            episodes, steps = inferred(suite.task, (WALL_AFTER,))[WALL_AFTER]
            out.append({"suites": ",".join(names), "suite": suite.name, "episodes": episodes, "robot_steps": steps})
    return out


def main() -> None:
    pool, command = pool_and_command(__doc__, __file__)
    with pool:
        training = pool.map(training_like, SPEEDS)
        committed = pool.map(suites, SUITES)
        training, committed = list(training), [row for rows in committed for row in rows]
    record = {"command": command, "episodes": EPISODES, "seeds": list(SEEDS), "training_like": training,
              "suites": committed}  # fmt: skip
    total = len(SEEDS) * EPISODES
    lines = [f"# {__doc__.splitlines()[0]}", "", f"`{command}` (torch {torch.__version__}). Every grid of 200 steps "
             f"per episode; an episode counts where some wall is inferred at any of its grids.", "",
             f"Training-like episodes (env seeds {SEEDS[0]}-{SEEDS[-1]}, {total:,} per speed): episodes (robot-steps) "
             "with a wall inferred, per `walls` setting.", "",
             "| v_max (m/s) | " + " | ".join(f"walls={a}" for a in AFTERS) + " |",
             "| ---: | " + " | ".join("---:" for _ in AFTERS) + " |"]  # fmt: skip
    for row in training:
        cells = [f"{row['walls'][str(a)]['episodes']} ({row['walls'][str(a)]['robot_steps']})" for a in AFTERS]
        lines.append(f"| {row['speed']:g} | " + " | ".join(cells) + " |")
    lines += ["", f"The committed suites' episodes ({EPISODES:,} per suite) at `walls={WALL_AFTER}`:", "",
              "| `--suites` | suite | episodes with a wall | robot-steps |", "| --- | --- | ---: | ---: |"]  # fmt: skip
    lines += [f"| {r['suites']} | {r['suite']} | {r['episodes']} | {r['robot_steps']} |" for r in committed]
    write(HERE, "false_walls", record, lines)


if __name__ == "__main__":
    main()
