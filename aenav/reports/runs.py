"""The committed runs the reports read: where they are (under ``sota_runs/``, see
:mod:`aenav.artifacts`), which groups make Table 1 and the moving-obstacle rows, and how a group's
seeds are found. Library code shared by the paper report and its figures."""

from __future__ import annotations

import json
from pathlib import Path

from aenav.artifacts import output_dir
from aenav.reports.common import load_evals

ROOT = output_dir("")


def read_json(path: Path) -> dict | None:
    return json.loads(path.read_text()) if path.is_file() else None


def seed_dirs(group: Path) -> list[Path]:
    return sorted(p for p in group.glob("seed*") if (p / "metrics.json").is_file() or (p / "eval.json").is_file())


# (label, run group under the root, grid, the paper's Table 1 row: time, steps, episodes); the Table 1 groups are
# experiment=table1's sweep folders, ddpg_<obs>_grid<N> (the paper's DDPG on what obs= shows it)
TABLE1 = (
    ("raw grid, `obs=raw`", "table1/runs/ddpg_raw_grid10", "10×10", ("0.14", "462,815", "2,437")),
    ("raw grid, `obs=raw`", "table1/runs/ddpg_raw_grid20", "20×20", ("1.38", "5,849,234", "11,843")),
    ("raw grid, `obs=raw`", "table1/runs/ddpg_raw_grid40", "40×40", ("diverges", "–", "–")),
    ("AE code, `obs=paper` (the paper's method)", "table1/runs/ddpg_paper_grid40", "40×40",
     ("converges (no figure given)", "–", "–")),
    ("raw grid, `obs=raw`, the paper's budget", "table1/paper_budget/ddpg_raw_grid10", "10×10",
     ("0.14", "462,815", "2,437")),
    ("raw grid, `obs=raw`, the paper's budget", "table1/paper_budget/ddpg_raw_grid40", "40×40", ("diverges", "–", "–")),
    ("AE code, `obs=paper`, the paper's budget", "table1/paper_budget/ddpg_paper_grid40", "40×40",
     ("converges (no figure given)", "–", "–")),
    ("local view + TD3, `experiment=local_td3`", "navigation/final/static", "40×40", None),
    ("local view + TD3, `experiment=local_td3_moving`", "navigation/final/moving", "40×40, moving", None),
    ("route frame + TD3, `experiment=route_td3`", "navigation/final/route", "40×40", None),
    ("route frame + TD3, `experiment=route_td3_moving`", "navigation/final/route_moving", "40×40, moving", None),
    ("predictive frame + TD3, `experiment=predictive_td3`", "navigation/final/predictive_frame", "40×40, moving", None),
)  # fmt: skip
PAPER_BUDGET = "table1/paper_budget/"
"""The Table 1 runs at the paper's own budget (``sota_runs/table1/run_paper_budget.sh``)."""


def curves_name(group: str) -> str:
    """The convergence-curve figure of a Table 1 group (``curves_ddpg_raw_grid10.png``; the paper-budget
    runs ``curves_paper_budget_ddpg_raw_grid10.png``), under ``sota_runs/table1/``."""
    name = group.rsplit("/", 1)[-1]
    return f"curves_paper_budget_{name}.png" if group.startswith(PAPER_BUDGET) else f"curves_{name}.png"


DYNAMIC = (
    ("paper (`obs=paper`)", "dynamic/paper", None),
    ("best static (`experiment=local_td3`)", "dynamic/local_td3", "static"),
    ("best moving (`experiment=local_td3_moving`)", "dynamic/local_td3_moving", "moving"),
    ("route frame (`experiment=route_td3`)", "dynamic/route_td3", "route"),
    ("route frame, moving (`experiment=route_td3_moving`)", "dynamic/route_td3_moving", "route_moving"),
    ("predictive frame (`experiment=predictive_td3`)", "dynamic/predictive_td3", "predictive_frame"),
    ("forecast planner (`--policy forecast:`)", "dynamic/forecast", "forecast"),
)
"""(label, the speeds-suite runs' group, the ``navigation/final/`` row whose seeds they evaluate: None for the
paper's Table 1 runs); ``sota_runs/run.sh planners`` writes them."""


def dynamic_results(root: Path) -> tuple[dict, dict]:
    """``({label: [eval per seed]}, baselines eval)`` for the speeds suites."""
    learned = {}
    for label, group, _ in DYNAMIC:
        evals = [e for d in seed_dirs(root / group) if (e := read_json(d / "eval.json"))]
        if evals:
            learned[label] = evals
    return learned, load_evals(root / "dynamic" / "baselines")
