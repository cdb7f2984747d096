"""How tight is the oracle's bound? Its success against its search horizon and branching.

    python sota_runs/baselines/oracle_sweep.py   # -> sota_runs/baselines/oracle_sweep.{json,md}

The oracle (``aenav.planners.OraclePlanner``, privileged: it plans on the true obstacle tracks) on
the episodes of ``sota_runs/dynamic/baselines/`` (``speeds``: v_max 0.5 and 1 m/s) and of
``sota_runs/baselines/`` (the MovingAI maze), 1000 episodes each: one row per (horizon, branching),
beam 16. If success stops rising with the horizon and the branching, the default's success is a
tight estimate of the share of episodes that any planner can solve.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import torch

from aenav.evaluation.metrics import episode_metrics
from aenav.evaluation.rollout import rollout
from aenav.evaluation.suites import make_suites
from aenav.planners import OraclePlanner

HERE = Path(__file__).resolve().parent
GRID = [(1, 8), (2, 8), (2, 4), (3, 8)]  # (horizon, branching); (3, 8) is the default
SUITES = (("speeds", "speed_0.5"), ("speeds", "speed_1"), ("static,moving,movingai", "movingai/maze-32-32-4"))


def main() -> None:
    torch.set_num_threads(1)
    rows = []
    for horizon, branching in GRID:
        row = {"horizon": horizon, "branching": branching, "beam": 16}
        for names, suite_name in SUITES:
            suite = next(s for s in make_suites(names.split(",")) if s.name == suite_name)
            done = rollout(suite.task, OraclePlanner(horizon, branching, 16), 1000, record_obstacles=False)
            row[suite_name] = episode_metrics(done, suite.task.config)["success"]
        rows.append(row)
        print(row, flush=True)
        write(rows)


def write(rows: list[dict]) -> None:
    """The table so far (rewritten after each row, so that a stopped sweep keeps what it measured)."""
    default = OraclePlanner()
    lines = ["# The oracle's success against its horizon and branching", "",
             f"`python sota_runs/baselines/oracle_sweep.py` (1000 episodes per suite, the episodes of the baselines; "
             f"beam 16; the default is horizon {default.horizon}, branching {default.branching}). Branching counts "
             "the headings spread over the circle; the search also tries the heading straight at the target (and, "
             "on maps that do not move, the one down the distance field).", "",
             "| horizon | branching | " + " | ".join(s for _, s in SUITES) + " |",
             "| ---: | ---: |" + " ---: |" * len(SUITES)]  # fmt: skip
    for row in rows:
        lines.append(f"| {row['horizon']} | {row['branching']} | " + " | ".join(f"{row[s]:.1%}" for _, s in SUITES)
                     + " |")  # fmt: skip
    (HERE / "oracle_sweep.json").write_text(json.dumps({"command": " ".join(sys.argv), "rows": rows}, indent=2) + "\n")
    (HERE / "oracle_sweep.md").write_text("\n".join([*lines, ""]))


if __name__ == "__main__":
    main()
