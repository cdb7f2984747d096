"""The navigation report (``sota_runs/navigation/README.md``) from the committed runs.

    python -m aenav.reports.navigation [--root sota_runs/navigation] [--check]

Reads every ``<root>/<group>/<row>/seed<k>/`` run dir (``metrics.json`` from ``train.py``,
``.hydra/overrides.yaml``, ``eval.json`` from ``aenav.evaluate`` where present) and the
committed baselines (``sota_runs/baselines/<planner>/eval.json``, the same episodes), and writes
the ablation table (success at the row's frame budget and time to 90 %, per seed), the final
table (every suite, mean and spread over seeds, next to every classical planner bare and behind
the same shield, and the privileged oracle), and the goals, each compared like with like: the
network alone against the best bare classical planner, the network behind the shield against the
best shielded one. ``--check`` fails if the README on disk differs.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import yaml

from aenav.artifacts import output_dir
from aenav.envs.config import LEARNING_FIELDS
from aenav.evaluation.suites import SPEEDS, speed_suite
from aenav.reports.cli import report_main
from aenav.reports.common import (
    BASELINE_ORDER,
    ORACLE,
    best_classical,
    load_evals,
    oracle_success,
    shown,
    spread,
    suite_metrics,
    variants,
)
from aenav.reports.runs import DYNAMIC, read_json, seed_dirs
from aenav.task.outcomes import OUTCOMES

ROOT = output_dir("navigation")
RATES = OUTCOMES


@dataclass(frozen=True)
class Target:
    """One suite's success targets (issue 15): behind the shield and for the network alone, each at
    least ``level``, and, where a margin is set, that many points above the best classical planner
    given the same help, the margin capped at the oracle's success − 0.5 points."""

    suite: str
    shielded: float
    bare: float
    shielded_margin: float = 0.0
    bare_margin: float = 0.0
    path_ratio: float | None = None


MOVINGAI = ("maze-32-32-4", "random-32-32-10", "random-32-32-20", "room-32-32-4")
TARGETS = (
    Target("static", 0.995, 0.98, path_ratio=1.05),
    *(Target(f"movingai/{name}", 0.97, 0.95) for name in MOVINGAI),
    Target("moving_0.5", 0.985, 0.95, shielded_margin=0.02, bare_margin=0.10),
    Target("moving_1", 0.97, 0.90, shielded_margin=0.04),
)
"""Issue 15's targets per suite; the last, "the whole speeds sweep", is :data:`SWEEP` (its runs are
``sota_runs/dynamic/``'s, on the ``speeds`` suites)."""

SWEEP = tuple(speed for speed in SPEEDS if speed > 0)
"""The speeds of the sweep's target: above the best classical planner with the same help at every one."""
BASES = ("predictive", "predictive_risk", "predictive_tracked", "predictive_boxed", "astar", "straight")
"""The classical planners shown beside each goal (the oracle first)."""


OBS_FIELDS = ("pose", "history", "visits", "patch_size")
"""The fields that moved from ``ae`` to ``obs`` (older runs recorded ``ae.visits=…``)."""
OBS_CHOICES = {"ae=none": "obs=raw", "ae=local": "obs=local", "ae=ego": "obs=ego"}
"""Older runs chose the observation in the ``ae`` group (``ae=ego`` also picked its autoencoder, as
``obs=ego`` does now)."""
AGENT_CHOICES = {"agent=td3_local": ("agent=td3", "obs=local"), "agent=ddpg_raw": ("agent=ddpg", "obs=raw")}
"""Older agents that picked an observation too: the agent now, and that observation unless the run chose one."""


def renamed(overrides: list[str]) -> list[str]:
    """Overrides as they are spelt now: runs made before the action and reward moved to the env recorded
    ``agent.action=…`` (the same setting as ``env.action=…``); runs made before the ``obs`` group,
    ``ae.visits=…`` for ``obs.visits=…``, ``ae=local`` for ``obs=local`` and ``agent=td3_local`` for
    ``agent=td3 obs=local`` (``ae.patch_size`` stays the autoencoder's where the run chose ``ae=ego``)."""
    chose_obs = any(o in OBS_CHOICES or o.startswith("obs=") for o in overrides)
    own_autoencoder = "ae=ego" in overrides
    out: list[str] = []
    for override in overrides:
        key, sep, value = override.partition("=")
        group, _, name = key.partition(".")
        if override in OBS_CHOICES:
            new = [OBS_CHOICES[override]]
        elif override in AGENT_CHOICES:
            agent, obs = AGENT_CHOICES[override]
            new = [agent] if chose_obs else [agent, obs]
        elif group == "agent" and name in LEARNING_FIELDS:
            new = [f"env.{name}{sep}{value}"]
        elif group == "ae" and name in OBS_FIELDS and not (name == "patch_size" and own_autoencoder):
            new = [f"obs.{name}{sep}{value}"]
        else:
            new = [override]
        out += [o for o in new if o not in out]
    return out


def load_run(run_dir: Path) -> dict:
    metrics = json.loads((run_dir / "metrics.json").read_text())
    overrides_file = run_dir / ".hydra" / "overrides.yaml"
    overrides = yaml.safe_load(overrides_file.read_text()) if overrides_file.is_file() else []
    # What makes the configuration (the budget has its own column; seed, logging, paths, compiling do not count).
    overrides = renamed([
        o for o in overrides
        if not o.startswith(("hydra.", "progress", "seed=", "logger=", "train.total_frames=", "train.compile="))
    ])  # fmt: skip
    evaluation = run_dir / "eval.json"
    return {
        "dir": run_dir, "metrics": metrics, "overrides": overrides,
        "eval": json.loads(evaluation.read_text()) if evaluation.is_file() else None,
    }  # fmt: skip


def load_rows(group: Path) -> dict[str, list[dict]]:
    """``{row: [run per seed]}``, rows in folder order (the run script numbers them)."""
    rows = {}
    for row in sorted(p for p in group.iterdir() if p.is_dir()):
        runs = [load_run(seed) for seed in sorted(row.glob("seed*")) if (seed / "metrics.json").is_file()]
        if runs:
            rows[row.name] = runs
    return rows


def time_to(runs_metrics: dict, level: float) -> float | None:
    """Seconds of training until the first evaluation at or above ``level`` (``None``: never)."""
    for evaluation in runs_metrics["evaluations"]:
        if evaluation["success"] >= level:
            return evaluation["seconds"]
    return None


def minutes(seconds: list[float | None]) -> str:
    reached = [s for s in seconds if s is not None]
    if not reached:
        return "not reached"
    text = ", ".join("–" if s is None else f"{s / 60:.1f}" for s in seconds)
    return f"{text} min"


def ablation_table(rows: dict[str, list[dict]]) -> list[str]:
    lines = [
        "| row | overrides (on `experiment=local_td3`) | seeds | frames | wall (min) | success | collision | timeout | "
        "time to 90 % |",
        "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- |",
    ]
    for name, runs in rows.items():
        final = [r["metrics"]["final_eval"] for r in runs]
        overrides = [o for o in runs[0]["overrides"] if o != "experiment=local_td3"]
        lines.append(
            f"| {name} | {' '.join(f'`{o}`' for o in overrides) or '(none)'} | {len(runs)} | "
            f"{runs[0]['metrics']['frames']:,} | {spread([r['metrics']['seconds'] / 60 for r in runs], '{:.1f}')} | "
            f"{spread([f['success'] for f in final])} | {spread([f['collision'] for f in final])} | "
            f"{spread([f['truncated'] for f in final])} | {minutes([time_to(r['metrics'], 0.9) for r in runs])} |"
        )
    return lines


def route_ablation_table(rows: dict[str, list[dict]]) -> list[str]:
    """Success per suite of each ``experiment=route_td3`` row less one piece: the network alone, then
    behind the shield (``aenav.evaluate``'s ``eval.json`` in the row's seed dir, the same episodes)."""
    evaluated = {name: [r["eval"] for r in runs if r["eval"]] for name, runs in rows.items()}
    suites = list(next((e[0]["suites"] for e in evaluated.values() if e), {}))
    head = ["row", "overrides (on `experiment=route_td3`)", "frames", "wall (min)", *(f"{s}" for s in suites)]
    lines = ["| " + " | ".join(head) + " |", "| --- | --- | ---: | ---: |" + " ---: |" * len(suites)]
    for name, runs in rows.items():
        overrides = [o for o in runs[0]["overrides"] if o != "experiment=route_td3"]
        cells = []
        for suite in suites:
            pair = [spread([m["success"] for m in suite_metrics(evaluated[name], suite, v)]) for v in ("", "+shield")]
            cells.append(" / ".join(pair))
        lines.append(
            f"| {name} | {' '.join(f'`{o}`' for o in overrides) or '(none)'} | {runs[0]['metrics']['frames']:,} | "
            f"{spread([r['metrics']['seconds'] / 60 for r in runs], '{:.1f}')} | " + " | ".join(cells) + " |"
        )
    return lines


def row_command(command: str) -> tuple[str, str]:
    """An ablation row's ``aenav evaluate`` command as its ``--policy`` spec and the flags it sets beyond
    the policy, the episodes and where it writes (``--track-bins=none``)."""
    common = ("--policy", "--suites", "--episodes", "--threads", "--out")
    words, spec, kept = command.split()[3:], "", []  # (after "python -m aenav.evaluate")
    while words:
        word = words.pop(0)
        if word in common:
            value = words.pop(0)
            spec = value if word == "--policy" else spec
        elif word.split("=")[0] not in common:
            kept.append(word)
    return spec, " ".join(kept)


def forecast_ablation_table(group: Path, baselines: dict) -> list[str]:
    """Success (collision) per suite of each ``<group>/<row>/eval.json`` (one policy each, one
    ``aenav evaluate`` command, the same episodes), then the references from the baselines."""

    def number(row: Path) -> tuple[int, str]:  # 10_… after 9_…
        head = row.name.split("_")[0]
        return (int(head) if head.isdigit() else 1 << 30, row.name)

    rows = {row.name: read_json(row / "eval.json") for row in sorted(group.iterdir(), key=number)
            if (row / "eval.json").is_file()}  # fmt: skip
    if not rows:
        return ["(no evaluated rows yet)"]
    suites = list(next(iter(rows.values()))["suites"])
    lines = ["| row | `--policy` (and flags) | " + " | ".join(suites) + " |",
             "| --- | --- |" + " ---: |" * len(suites)]  # fmt: skip

    def cells(by_suite: list[dict | None]) -> str:
        shown_cells = ["–" if m is None else f"{m['success']:.1%} ({m['collision']:.1%})" for m in by_suite]
        return " | ".join(shown_cells) + " |"

    for name, result in rows.items():
        (policy,) = {key for by_policy in result["suites"].values() for key in by_policy}
        spec, options = row_command(result["command"])
        lines.append(f"| {name} | `{spec}`{f' `{options}`' if options else ''} | "
                     + cells([result["suites"][s].get(policy) for s in suites]))  # fmt: skip
    for reference in ("predictive_tracked+shield", "predictive_boxed+shield", ORACLE):
        found = [baselines["suites"].get(s, {}).get(reference) for s in suites]
        if any(found):
            label = shown(reference, baselines["privileged"])
            lines.append(f"| *reference* | {label} (`sota_runs/baselines/`) | " + cells(found))
    return lines


def final_table(rows: dict[str, list[dict]], baselines: dict) -> list[str]:
    evaluated = {name: [r for r in runs if r["eval"]] for name, runs in rows.items()}
    evaluated = {name: runs for name, runs in evaluated.items() if runs}
    if not evaluated:
        return ["(no evaluated runs yet)"]
    suites = list(next(iter(evaluated.values()))[0]["eval"]["suites"])
    lines = ["| suite | policy | seeds | success | collision | out of map | timeout | path ratio (median) |",
             "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |"]  # fmt: skip
    for suite in suites:
        for name, runs in evaluated.items():
            evals = [r["eval"] for r in runs]
            for variant in variants(evals):
                metrics = suite_metrics(evals, suite, variant)
                if not metrics:
                    continue
                ratios = [m["path_ratio_median"] for m in metrics if m["path_ratio_median"] is not None]
                cells = [spread([m[k] for m in metrics]) for k in RATES] + [spread(ratios, "{:.3f}")]
                lines.append(f"| {suite} | **{name}{variant}** | {len(metrics)} | " + " | ".join(cells) + " |")
        for base in BASELINE_ORDER:
            m = baselines.get("suites", {}).get(suite, {}).get(base)
            if m is not None:
                ratio = "–" if m["path_ratio_median"] is None else f"{m['path_ratio_median']:.3f}"
                cells = " | ".join(f"{m[k]:.1%}" for k in RATES)
                lines.append(f"| {suite} | {shown(base, baselines.get('privileged', []))} | – | {cells} | {ratio} |")
    return lines


def asked(target: Target, variant: str, baselines: dict) -> tuple[float, str]:
    """The success a row must reach on ``target.suite`` with this help, and how that was set."""
    level, margin = (target.shielded, target.shielded_margin) if variant else (target.bare, target.bare_margin)
    best = best_classical(baselines, target.suite, variant)
    if not margin or best is None:
        return level, f"≥ {level:.1%}"
    ceiling = oracle_success(baselines, target.suite)
    relative = best[1] + margin if ceiling is None else min(best[1] + margin, ceiling - 0.005)
    need = max(level, relative)
    return need, f"≥ {need:.1%} (≥ {level:.1%}, and {shown(best[0])} {best[1]:.1%} + {100 * margin:.0f} points)"


def goal_table(runs: list[dict], baselines: dict, sweep: list[dict] | None = None,
               sweep_baselines: dict | None = None) -> list[str]:  # fmt: skip
    """Issue 15's targets for one final row, the worst seed behind the shield and as the network
    alone, beside the oracle, ``predictive`` (and its risk-aware, tracked and boxed variants), A* and the straight line
    given the same help, on the same episodes; then the speeds sweep's, from ``sweep`` (the row's seeds on the
    ``speeds`` suites) against ``sweep_baselines`` (the classical planners on those episodes)."""
    evals = [r["eval"] for r in runs if r["eval"]]
    if not evals:
        return ["(not evaluated yet)"]
    head = ["suite", "help", "seeds", "asked", "worst seed", "verdict", "oracle *(privileged)*", "predictive",
            "predictive, risk-aware", "predictive, tracked", "predictive, tracked, boxed", "replanning A*",
            "straight line"]  # fmt: skip
    lines = ["| " + " | ".join(head) + " |", "| --- | --- | ---: | --- | ---: | --- |" + " ---: |" * (1 + len(BASES))]
    alone = "none (network alone)" if all("frames" in r["metrics"] for r in runs) else "none (planner alone)"
    for target in TARGETS:
        for variant in ("+shield", ""):
            metrics = suite_metrics(evals, target.suite, variant)
            if not metrics:
                continue
            worst = min(m["success"] for m in metrics)
            level, rule = asked(target, variant, baselines)
            verdict = "met" if worst >= level else f"**missed by {100 * (level - worst):.1f} points**"
            if target.path_ratio is not None and variant:
                ratio = max(m["path_ratio_median"] or 0.0 for m in metrics)
                rule += f", median path ratio ≤ {target.path_ratio}"
                verdict += f"; path ratio {ratio:.3f}: " + ("met" if ratio <= target.path_ratio else "**missed**")
            lines.append(_goal_row(target.suite, "shield" if variant else alone, len(metrics), rule, worst, verdict,
                                   baselines, variant))  # fmt: skip
    lines += sweep_rows(sweep or [], sweep_baselines or {}, alone)
    return lines


def sweep_rows(evals: list[dict], baselines: dict, alone: str) -> list[str]:
    """The speeds sweep's target, one row per speed and help: the worst seed above the best classical planner."""
    if not evals:
        return [f"| speeds sweep | – | 0 | above the best classical planner at {', '.join(f'{v:g}' for v in SWEEP)} "
                "m/s | – | **not evaluated** (`bash sota_runs/run.sh planners`) |" + " – |" * 6]  # fmt: skip
    lines = []
    for speed in SWEEP:
        suite = speed_suite(speed)
        for variant in ("+shield", ""):
            metrics = suite_metrics(evals, suite, variant)
            best = best_classical(baselines, suite, variant)
            if not metrics or best is None:
                continue
            worst = min(m["success"] for m in metrics)
            rule = f"> {best[1]:.1%} ({shown(best[0])})"
            if worst > best[1]:
                verdict = "met"
            elif worst == best[1]:
                verdict = "**missed** (level with it)"
            else:
                verdict = f"**missed by {100 * (best[1] - worst):.1f} points**"
            lines.append(_goal_row(suite, "shield" if variant else alone, len(metrics), rule, worst, verdict, baselines,
                                   variant))  # fmt: skip
    return lines


def _goal_row(suite: str, help_: str, seeds: int, rule: str, worst: float, verdict: str, baselines: dict,
              variant: str) -> str:  # fmt: skip
    """One goal's row: the worst seed's success and its verdict, beside the oracle and :data:`BASES`."""
    by_policy = baselines.get("suites", {}).get(suite, {})
    others = [by_policy.get(name, {}).get("success") for name in ("oracle", *(base + variant for base in BASES))]
    cells = [suite, help_, str(seeds), rule, f"{worst:.1%}", verdict,
             *("–" if v is None else f"{v:.1%}" for v in others)]  # fmt: skip
    return "| " + " | ".join(cells) + " |"


LATENCY_TARGETS = {False: (2.0, 20.0), True: (10.0, 100.0)}
"""Issue 15's inference targets, shield and field included: (one-robot p99 ms, µs per robot at B = 1024),
on static maps and on moving ones."""


def latency_lines(benches: list[dict]) -> list[str]:
    """Issue 15's latency targets against the route benchmark's runs (``sota_runs/run.sh performance-route``:
    ``sota_runs/benchmarks/route/inference.json`` at two torch threads, ``route_1thread/`` at one), every timed
    row with each run's figures; a target is met where the row meets it at either thread count (a user picks
    the threads for the batch: one robot's small ops may run as well on one thread as on two)."""
    if not benches:
        return ["(not measured yet: `bash sota_runs/run.sh performance-route`)"]
    threads = " / ".join(str(b["machine"]["torch_threads"]) for b in benches)
    lines = [
        f"`{b['command']}` ({b['machine']['cpu']}, {b['machine']['cores']} cores, "
        f"{b['machine']['torch_threads']} torch threads, {b['machine']['date']})."
        for b in benches
    ]
    lines = [" · ".join(lines), "",
             f"| planner | maps | one robot p99 (ms), {threads} threads | asked | per robot at B = 1024 (µs), "
             f"{threads} threads | asked | verdict |",
             "| --- | --- | ---: | ---: | ---: | ---: | --- |"]  # fmt: skip
    for name in benches[0]["rows"]:
        runs = [b["rows"][name] for b in benches if name in b["rows"]]
        moving = "moving maps" in name
        p99, per_robot = LATENCY_TARGETS[moving]
        best_p99 = min(r["one_robot_p99_ms"] for r in runs)
        best_batch = min(r["per_robot_at_1024_us"] for r in runs)
        missed = [f"p99 by {best_p99 - p99:.2f} ms"] if best_p99 > p99 else []
        if best_batch > per_robot:
            missed.append(f"B = 1024 by {best_batch - per_robot:.0f} µs")
        verdict = "met" if not missed else "**missed** (" + ", ".join(missed) + ")"
        one = " / ".join(f"{r['one_robot_p99_ms']:.2f}" for r in runs)
        batch = " / ".join(f"{r['per_robot_at_1024_us']:.1f}" for r in runs)
        lines.append(f"| {name} | {'moving' if moving else 'static'} | {one} | ≤ {p99:g} | {batch} | ≤ {per_robot:g} "
                     f"| {verdict} |")  # fmt: skip
    return lines


def contribution_lines(rows: dict[str, list[dict]], baselines: dict) -> list[str]:
    """What the shield and what learning contribute, suite by suite (mean over seeds): the straight
    line alone and behind the shield (the shield's share), each learned planner alone and behind it
    (learning's share is its gain over the straight line with the same help), the best classical
    planner with each help, and the oracle."""
    suites = list(baselines.get("suites", {}))
    learned = {name: [r["eval"] for r in runs if r["eval"]] for name, runs in rows.items()}
    head = ["suite", "straight line", "+ shield"]
    for name in learned:
        head += [f"learned `{name}`", f"learned `{name}` + shield"]
    head += ["best classical", "best classical + shield", "oracle *(privileged)*"]
    lines = ["| " + " | ".join(head) + " |", "| --- |" + " ---: |" * (len(head) - 1)]

    def rate(value: float | None) -> str:
        return "–" if value is None else f"{value:.1%}"

    for suite in suites:
        by_policy = baselines["suites"][suite]
        cells = [rate(by_policy.get("straight", {}).get("success")),
                 rate(by_policy.get("straight+shield", {}).get("success"))]  # fmt: skip
        for evals in learned.values():
            for variant in ("", "+shield"):
                values = [m["success"] for m in suite_metrics(evals, suite, variant)]
                cells.append(rate(sum(values) / len(values) if values else None))
        for variant in ("", "+shield"):
            best = best_classical(baselines, suite, variant)
            cells.append("–" if best is None else f"{best[1]:.1%} ({shown(best[0])})")
        cells.append(rate(oracle_success(baselines, suite)))
        lines.append(f"| {suite} | " + " | ".join(cells) + " |")
    return lines


def budget_line(name: str, runs: list[dict]) -> str:
    """A row's training per seed: frames of RL, or a forecaster's supervised updates (the planner
    searching with it is not trained)."""

    def seed(r: dict) -> str:
        m = r["metrics"]
        if "frames" not in m:
            return f"seed {r['dir'].name[4:]}: {m['updates']:,} supervised updates in {m['wall_s'] / 60:.1f} min"
        return (f"seed {r['dir'].name[4:]}: {m['frames']:,} frames in {m['seconds'] / 60:.1f} min, "
                f"time to 90 % {minutes([time_to(m, 0.9)])}")  # fmt: skip

    return f"- {name}: " + "; ".join(seed(r) for r in runs)


def render(root: Path = ROOT, baselines_dir: Path | None = None) -> str:
    baselines = load_evals(baselines_dir or root.parent / "baselines")
    commands = (root / "run.sh").read_text() if (root / "run.sh").is_file() else ""
    out = ["# Making the learned planner navigate", "",
           "Generated by `python -m aenav.reports.navigation` from the run dirs below; every run was made by "
           "`run.sh` (listed at the end) on the project's 2-core CPU machine, one thread per run, two runs at a time.",
           ""]  # fmt: skip
    ablation = root / "ablation"
    if ablation.is_dir():
        out += ["## Ablation (static 40×40 maps)", "",
                "Each row changes `experiment=local_td3` by its overrides; success, collision and timeout are the "
                "final deterministic evaluation of `train.py` (200 held-out episodes), mean (min–max) over seeds. "
                "Time to 90 % is per seed, training wall clock.", "",
                *ablation_table(load_rows(ablation)), ""]  # fmt: skip
    route_ablation = root / "route_ablation"
    if route_ablation.is_dir():
        out += ["## Ablation of `experiment=route_td3` (issue 15)", "",
                "Each row removes one piece of `experiment=route_td3` (the prior needs the actor's start, so "
                "`2_no_actor_start` drops both), one seed, the same frame budget; success of `python -m "
                "aenav.evaluate` on the same episodes for every row (`run.sh route-ablation`): the network "
                "alone / behind the shield.", "",
                *route_ablation_table(load_rows(route_ablation)), ""]  # fmt: skip
    forecast_ablation = root / "forecast_ablation"
    if forecast_ablation.is_dir():
        out += ["## Ablation of `forecast` (issue 15)", "",
                "Each row removes one piece of the `forecast` configuration behind the shield (seed 0's forecaster, "
                "`final/forecast/seed0`), one `aenav evaluate` command each (`run.sh forecast-ablation`; the row's "
                "policy spec and flags below), 1000 episodes per suite, the episodes of the final evaluation and "
                "the baselines (each suite in the same place of `--suites`): success (collision). `weight=0` is "
                "the tracked planner with the second search of the boxed-in robots (`predictive_boxed`, but for the "
                "configuration's one-step search on settled grids); `boxed_scale=1` drops that second search "
                "(`aenav.planners.forecast.BOXED_SCALE`); the carry and the velocity bins are the tracked "
                "bound's (`aenav.shield.tracked`, `aenav.shield.binned`); `shield1` drops the shield's lookahead, "
                "`shield_untracked` its tracking; row 7 swaps the forecaster for `levers/forecast_arch/`'s "
                "`narrow_16_mixed_speeds`, the same network trained a quarter of the updates. The training-side rows "
                "swap it for one trained as the configuration's less one piece, the same seed and updates, by "
                "`run.sh forecast-ablation` into the row's folder: 9, one v_max per batch of sequences "
                "(`forecast.speed_mix=1`); 10, the fastest suite's v_max alone (`forecast.v_max_low=1.0`); 11, the "
                "former configuration's network, 32 channels at dilations 1, 2, 4, 8 (a 15-cell receptive field "
                "against 10; the forecaster of the levers before `levers/narrow_boxed/`); 13, 32 channels at the "
                "configuration's dilations. Row 12 searches settled grids three steps deep, as the tracked planners "
                "do (`static_horizon=3`: `levers/static_horizon/`).", "",
                *forecast_ablation_table(forecast_ablation, baselines), ""]  # fmt: skip
    final = root / "final"
    if final.is_dir():
        rows = load_rows(final)
        out += ["## Final evaluation", "",
                "`python -m aenav.evaluate` on each seed's `agent.pt` (1000 episodes per suite, the episodes of "
                "`sota_runs/baselines/`), mean (min–max) over seeds; the classical planners from "
                "`sota_runs/baselines/<planner>/eval.json` (`bash sota_runs/baselines/run.sh`), each bare and "
                "behind the same shield. `+shield`: behind `aenav.shield.SafetyShield` (`--policy shield:PATH`: "
                "the bound on where moving obstacles can be, narrowed by the motion tracked over eight grids per "
                "velocity bin, and its one-step lookahead); `+shield1`: the same without the lookahead "
                "(`shield1:PATH`), the shield's ablation. *(privileged)*: the oracle is "
                "handed the true obstacle state (an upper bound, not a policy to deploy).",
                "", *final_table(rows, baselines), ""]  # fmt: skip
        out += ["### Against the goals", "",
                "Issue 15's targets, on the worst of the row's seeds. Like with like: the network alone against "
                "the classical planners bare, behind the shield against the same planners behind the same shield "
                "(the help column); a margin over the best classical planner is capped at the oracle's success − "
                "0.5 points, the oracle's success being the share of these episodes that can be solved at all.",
                ""]  # fmt: skip
        sweeps = {final: [e for d in seed_dirs(root.parent / group) if (e := read_json(d / "eval.json"))]
                  for _, group, final in DYNAMIC if final}  # fmt: skip
        sweep_baselines = load_evals(root.parent / "dynamic" / "baselines")
        for name, runs in rows.items():
            out += [f"#### `{name}`", "", *goal_table(runs, baselines, sweeps.get(name), sweep_baselines), ""]
        benches = [root.parent / "benchmarks" / run / "inference.json" for run in ("route", "route_1thread")]
        out += ["#### Inference latency", "",
                "Issue 15's targets, shield and distance field included: one robot p99 ≤ 2 ms on static maps and "
                "≤ 10 ms on moving maps; per robot at B = 1024, ≤ 20 µs static and ≤ 100 µs moving (`aenav.Policy` "
                "computes the field and the route from what `act(grid, position, target)` receives).", "",
                *latency_lines([json.loads(b.read_text()) for b in benches if b.is_file()]), ""]  # fmt: skip
        out += ["### What the shield and learning contribute", "",
                "Success (mean over seeds) on the same episodes. The shield's share is the straight line's gain "
                "behind it; learning's share is a learned planner's gain over the straight line with the same help. "
                "Learning earns its place only where the learned planner beats the best classical planner given "
                "the same help.", "",
                *contribution_lines(rows, baselines), ""]  # fmt: skip
        out += ["### Training budget", "", *(budget_line(name, runs) for name, runs in rows.items()), ""]
        pictures = [f"![{p.stem}]({p.name})" for p in sorted(root.glob("*.png"))]
        if pictures:
            out += ["### Figures", "",
                    "Evaluation success and steps per episode while training (mean, min–max over seeds) per "
                    "configuration; the `static` and `route` planners' paths next to A* on six random maps; and "
                    "both behind the shield on the room map of issue 15 (`plan_room_*.png`, from `aenav plan`: the "
                    "local view zig-zags near the start, the route frame goes through; `run.sh figures`).", "",
                    *pictures, ""]  # fmt: skip
    if commands:
        out += ["## Commands (`run.sh`)", "", "```bash", commands.rstrip(), "```", ""]
    return "\n".join(out)


def main(argv: list[str] | None = None) -> None:
    report_main("aenav.reports.navigation", __doc__, ROOT, render, argv)


if __name__ == "__main__":
    main()
