"""How many robots of the evaluation's moving suites ever see a grid that counts as settled (issue 15).

A planner's ``static_horizon`` changes only the plans of robots whose grid has settled (``GridHistory`` with the
planners' ``settle=5``: the same grid for five steps from the episode's start). Obstacles move on their own, so
which robots those are does not depend on the policy: this rolls each moving suite's 1000 episodes (the places
of ``sota_runs/baselines/``'s ``--suites``) for their whole step budget and counts them.

    python sota_runs/navigation/levers/static_horizon/settled.py   # -> static_horizon/settled.{md,json}
"""

from __future__ import annotations

import json
from pathlib import Path

import torch

from aenav.evaluation.suites import make_suites
from aenav.planners import PredictivePlanner
from aenav.shield.history import GridHistory

GROUPS = (["static", "moving", "movingai"], ["speeds"])  # the baselines' and the final evaluations' --suites
EPISODES = 1000
SETTLE = PredictivePlanner().history.settle  # the planners' own rule


def count(names: list[str]) -> dict[str, int]:
    counts = {}
    for suite in make_suites(names):
        if not suite.task.config.moving:
            continue
        task, state = suite.task, suite.task.reset(EPISODES)
        history, ever = GridHistory(SETTLE, 3), torch.zeros(EPISODES, dtype=torch.bool)
        for _ in range(task.config.max_steps):
            ever |= ~history.update(state.grid.float())
            state, _ = task.step(state, torch.zeros(EPISODES))
        counts[suite.name] = int(ever.sum())
    return counts


def main() -> None:
    torch.set_num_threads(1)
    out = Path(__file__).resolve().parent
    command = f"python {(out / 'settled.py').relative_to(out.parents[3])}"
    rows = {",".join(names): count(names) for names in GROUPS}
    (out / "settled.json").write_text(json.dumps({"command": command, "episodes": EPISODES, "rows": rows}, indent=1))
    table = [f"| {group} | {suite} | {n} |" for group, by_suite in rows.items() for suite, n in by_suite.items()]
    lines = [
        "# Robots of the moving suites whose grid ever counts as settled",
        "",
        f"`{command}`: of {EPISODES} episodes per suite, those whose grid stays the same for their first {SETTLE} "
        "steps (and so is planned as a map that stays until it changes), over the whole step budget.",
        "",
        "| `--suites` | suite | robots |",
        "| --- | --- | ---: |",
        *table,
    ]
    (out / "settled.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
