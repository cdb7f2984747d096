"""The figures of ``sota_runs/README.md`` from the committed run outputs.

    python -m aenav.reports.figures [--root sota_runs]

Writes ``table1/curves_<run group>.png`` (Figures 3–4, per grid), ``figures/fig7_paths.png``
(Figure 7: the paper's configuration, the best one and A* on six random maps) and
``figures/dynamic_success.png`` (success against obstacle speed). Kept apart from the
README generator, which reads numbers only, so that the README check needs no plotting.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from aenav.evaluation.policies import load_policy
from aenav.plots import plot_curves, plot_paths, plot_success_vs_speed
from aenav.reports.common import BASELINE_ORDER, shown, suite_metrics, variant_of, variants
from aenav.reports.runs import ROOT, TABLE1, curves_name, dynamic_results, seed_dirs

PAPER_AGENT = "table1/runs/ddpg_paper_grid40/seed0/agent.pt"
BEST_AGENT = "navigation/final/route/seed0/agent.pt"


def speed_series(evals: list[dict], variant: str = "") -> list[dict[float, float]]:
    """``[{v_max: success} per seed]`` from ``eval.json`` files of the ``speeds`` suite."""
    series = []
    for e in evals:
        speeds = [suite for suite in e["suites"] if suite.startswith("speed_")]
        found = {float(s.split("_", 1)[1]): suite_metrics([e], s, variant) for s in speeds}
        series.append({v: m[0]["success"] for v, m in found.items() if m})
    return series


ALONE, SHIELDED = "alone", "behind the safety shield (aenav.shield)"


def panel(variant: str) -> str:
    """The speeds figure's panel of a variant (``""``, ``"+shield"``, or another help, by its own name)."""
    return ALONE if not variant else SHIELDED if variant == "+shield" else variant


def make_figures(root: Path = ROOT) -> list[Path]:
    written = []
    for _, group, _, _ in TABLE1:
        dirs = [d for d in seed_dirs(root / group) if (d / "metrics.json").is_file()]
        if dirs and group.startswith("table1/"):
            written.append(plot_curves(dirs, root / "table1" / curves_name(group)))
    specs = {"replanning A*": "astar", "paper (AE code)": root / PAPER_AGENT, "best (route_td3)": root / BEST_AGENT}
    policies = dict(load_policy(f"{k}={v}") for k, v in specs.items() if v == "astar" or Path(v).is_file())
    written.append(plot_paths(policies, root / "figures" / "fig7_paths.png"))
    learned, baselines = dynamic_results(root)
    panels: dict[str, dict] = {ALONE: {}, SHIELDED: {}}  # a panel per help: like with like
    for label, evals in learned.items():
        for variant in variants(evals):
            panels.setdefault(panel(variant), {})[label.replace("`", "")] = speed_series(evals, variant)
    classical = set()
    for name in BASELINE_ORDER:
        if any(name in m for m in baselines.get("suites", {}).values()):
            only = {"suites": {s: {name: m[name]} for s, m in baselines["suites"].items() if name in m}}
            variant = variant_of(name)
            contender = shown(name.removesuffix(variant)).replace("*(privileged)*", "(privileged)")
            panels.setdefault(panel(variant), {})[contender] = speed_series([only], variant)
            classical.add(contender)
    if any(panels.values()):
        panels = {title: series for title, series in panels.items() if series}
        written.append(plot_success_vs_speed(panels, root / "figures" / "dynamic_success.png",
                                             dashed=frozenset(classical)))  # fmt: skip
    return written


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--root", type=Path, default=ROOT)
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    for path in make_figures(args.root):
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
