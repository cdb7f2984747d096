"""``sota_runs/README.md``: the paper's experiments next to what this project measured, with
a verdict per claim, made from the committed run outputs alone.

    python -m aenav.reports.paper [--root sota_runs] [--check]

Every figure in the README is read from a file that a script in this repository wrote
(``sota_runs/run.sh`` lists them); the paper's own figures are quoted from the paper.
``--check`` fails if the README on disk differs from what the files give.
"""

from __future__ import annotations

import json
import statistics
from pathlib import Path

import yaml

from aenav.evaluation.suites import SPEEDS, speed_suite
from aenav.reports.cli import report_main
from aenav.reports.common import (
    BASELINE_ORDER,
    best_classical,
    oracle_success,
    shown,
    spread,
    suite_metrics,
    variants,
)
from aenav.reports.runs import (
    DYNAMIC,
    PAPER_BUDGET,
    ROOT,
    TABLE1,
    curves_name,
    dynamic_results,
    read_json,
    seed_dirs,
)  # fmt: skip
from aenav.task.outcomes import OUTCOMES

PAPER_LIMIT_S = 0.07
"""The paper's inference-time claim (s)."""
STRAIGHT = "straight"
PAPER_POLICY = "aenav.Policy (ddpg_ae)"
"""The inference benchmark's row for the paper's configuration (the one its latency claim is about)."""
PAPER_STEPS = {"ddpg_raw_grid10": 462_815, "ddpg_raw_grid20": 5_849_234}
"""Table 1 of the paper: total time steps before convergence."""


def eval_every(run_dir: Path) -> int | None:
    """``train.eval_every`` of a run, from the config Hydra saved beside it."""
    config = run_dir / ".hydra" / "config.yaml"
    return yaml.safe_load(config.read_text())["train"]["eval_every"] if config.is_file() else None


def table1_rows(root: Path) -> list[dict]:
    rows = []
    for label, group, grid, paper in TABLE1:
        dirs = [d for d in seed_dirs(root / group) if (d / "metrics.json").is_file()]
        runs = [json.loads((d / "metrics.json").read_text()) for d in dirs]
        if runs and all(r.get("evaluations") for r in runs):
            rows.append({"label": label, "group": group, "grid": grid, "paper": paper, "runs": runs,
                         "eval_every": eval_every(dirs[0])})  # fmt: skip
    return rows


def table1(rows: list[dict]) -> list[str]:
    lines = ["| state, agent | grid | seeds | frames per run (evaluated every) | wall per run (min) | converged "
             "| time to converge (h) | steps before | episodes before | final success "
             "| paper: time / steps / episodes |",
             "| --- | --- | ---: | ---: | ---: | --- | ---: | ---: | ---: | ---: | --- |"]  # fmt: skip
    for row in rows:
        runs = row["runs"]
        conv = [r["convergence"] for r in runs if r["convergence"]["converged"]]
        frames = runs[0]["frames"]
        converged = f"{len(conv)} of {len(runs)}" if conv else f"no: 0 of {len(runs)} within {frames:,} frames"
        at = [spread([c["seconds"] / 3600 for c in conv], "{:.2f}"), spread([c["frames"] for c in conv], "{:,.0f}"),
              spread([c["episodes"] for c in conv], "{:,.0f}")] if conv else ["–", "–", "–"]  # fmt: skip
        paper = "–" if row["paper"] is None else " / ".join(row["paper"])
        lines.append(
            f"| {row['label']} | {row['grid']} | {len(runs)} | {frames:,} ({row['eval_every'] or 0:,}) | "
            f"{spread([r['seconds'] / 60 for r in runs], '{:.1f}')} | {converged} | {' | '.join(at)} | "
            f"{spread([r['final_eval']['success'] for r in runs])} | {paper} |"
        )
    return lines


def dynamic_table(learned: dict, baselines: dict) -> list[str]:
    lines = ["| v_max (m/s) | policy | seeds | success | collision | out of map | timeout |",
             "| ---: | --- | ---: | ---: | ---: | ---: | ---: |"]  # fmt: skip
    rates = OUTCOMES
    for speed in SPEEDS:
        suite = speed_suite(speed)
        for label, evals in learned.items():
            for variant in variants(evals, suite):
                per_seed = suite_metrics(evals, suite, variant)
                cells = [spread([m[k] for m in per_seed]) for k in rates]
                row = label + (f" {variant}" if variant else "")
                lines.append(f"| {speed:g} | **{row}** | {len(per_seed)} | " + " | ".join(cells) + " |")
        for name in BASELINE_ORDER:
            m = baselines.get("suites", {}).get(suite, {}).get(name)
            if m is not None:
                cells = [f"{m[k]:.1%}" for k in rates]
                label = shown(name, baselines.get("privileged", []))
                lines.append(f"| {speed:g} | {label} | – | " + " | ".join(cells) + " |")
    return lines


def mean_success(evals: list[dict], suite: str, variant: str = "") -> float | None:
    values = [m["success"] for m in suite_metrics(evals, suite, variant)]
    return statistics.fmean(values) if values else None


def baseline_success(baselines: dict, suite: str, name: str) -> float | None:
    return baselines.get("suites", {}).get(suite, {}).get(name, {}).get("success")


def inference_lines(root: Path) -> tuple[list[str], dict[str, float]]:
    bench = read_json(root / "benchmarks" / "inference.json")
    if bench is None:
        return ["(no inference benchmark yet)"], {}
    lines = [f"`{bench['command']}` · {bench['machine']['cpu']} · {bench['machine']['torch_threads']} torch threads · "
             f"{bench['machine']['date']}", "",
             "| policy | one robot p50 (ms) | one robot p99 (ms) | p99 against the paper's 70 ms "
             "| per robot at B = 1024 (µs) |", "| --- | ---: | ---: | ---: | ---: |"]  # fmt: skip
    for name, row in bench["rows"].items():
        lines.append(f"| {name} | {row['one_robot_p50_ms']:.3f} | {row['one_robot_p99_ms']:.3f} | "
                     f"{against_limit(row['one_robot_p99_ms'])} | {row['per_robot_at_1024_us']:.2f} |")  # fmt: skip
    learned = {name: r["one_robot_p99_ms"] for name, r in bench["rows"].items() if name.startswith("aenav.Policy")}
    return lines, learned


def against_limit(p99_ms: float) -> str:
    """``"19× under"`` / ``"1.1× over"``: a p99 latency against the paper's 70 ms."""
    ratio = PAPER_LIMIT_S * 1000 / p99_ms
    if ratio >= 1:
        return f"{ratio:,.0f}× under" if ratio >= 2 else f"{ratio:.1f}× under"
    return f"{1 / ratio:.1f}× over"


def performance_lines(root: Path) -> list[str]:
    perf = root / "performance" / "side_by_side.md"
    if not perf.is_file():
        return ["(no side-by-side benchmark yet)"]
    text = perf.read_text().strip().splitlines()
    body = [("#" + line) if line.startswith("## ") else line for line in text[2:]]  # demote its headings
    payload = json.loads((root / "performance" / "side_by_side.json").read_text())
    env = {(r["maps"], r["impl"].split(",")[0]): r["median"] for r in payload["env"]}
    updates = payload["updates"]
    lines = [*body, "", "Ratios (medians):"]
    for maps in ("static", "moving"):
        if (maps, "NavEnv.step") in env and (maps, "Gymnasium loop") in env:
            ratio = env[maps, "NavEnv.step"] / env[maps, "Gymnasium loop"]
            lines.append(f"- {maps}: `NavEnv.step` at B = 4096 is {ratio:,.0f}× the Gymnasium loop in robot-steps/s.")
    if "pipeline" in updates and "bare torch" in updates:
        ratio = updates["pipeline"]["median"] / updates["bare torch"]["median"]
        lines.append(f"- DDPG updates: the pipeline runs at {ratio:.2f}× bare torch.")
    learners = {r["learner"]: r for r in payload.get("learners", [])}
    if len(learners) == 2:
        ours, sb3 = learners.values()
        ratio = ours["frames_per_s"] / sb3["frames_per_s"]
        lines.append(f"- Training (updates and evaluations included): this pipeline at {ratio:.2f}× the frames/s "
                     "of Stable-Baselines3 DDPG.")  # fmt: skip
    return [*lines, ""]


def ae_section(root: Path) -> list[str]:
    out = []
    for kind, what in (("paper", "the paper's autoencoder (Tables 2–3: 1600-100-10-100-1600)"),
                       ("ego", "the egocentric variant (the window around the robot)")):  # fmt: skip
        report = root / "autoencoder" / kind / "ae_quality.md"
        if report.is_file():
            lines = report.read_text().splitlines()
            out += [f"### `ae={kind}`: {what}", "",
                    f"`python -m aenav.encoders.train ae={kind} hydra.run.dir=sota_runs/autoencoder/{kind}`", "",
                    *"\n".join(line for line in lines[1:] if not line.startswith("# ")).strip().splitlines(),
                    ""]  # fmt: skip
    return out or ["(no autoencoder reports yet)"]


def verdicts(rows: list[dict], learned: dict, baselines: dict, p99_ms: dict[str, float]) -> list[str]:
    """One line per claim: holds / does not hold / partly / not reproduced, and the evidence."""
    by_group = {row["group"]: row for row in rows}
    paper_budget = PAPER_STEPS["ddpg_raw_grid10"]  # the budget the paper-budget runs are held to

    def converged(name: str) -> tuple[int, int, int, dict] | None:
        """(seeds converged, seeds, frames per run, row) of a Table 1 configuration, at the paper's
        budget where those runs exist, else at the short budget."""
        row = by_group.get(PAPER_BUDGET + name) or by_group.get("table1/runs/" + name)
        if row is None:
            return None
        runs = row["runs"]
        return sum(r["convergence"]["converged"] for r in runs), len(runs), min(r["frames"] for r in runs), row

    def within(c) -> str:
        return f"Table 1: {c[0]} of {c[1]} seeds converged within {c[2]:,} frames"

    out = ["| claim of the paper | verdict | evidence |", "| --- | --- | --- |"]
    for name, grid in (("ddpg_raw_grid10", "10×10"), ("ddpg_raw_grid20", "20×20")):
        if (c := converged(name)) is None:
            continue
        steps, full = PAPER_STEPS[name], c[2] >= PAPER_STEPS[name]
        verdict = "holds" if c[0] else ("does not hold" if full else "not reproduced at this budget")
        more = ")" if full else f", {steps / c[2]:.0f}× more)"
        evidence = f"{within(c)} (the paper converged after {steps:,}{more}"
        if not full:
            rates = [r["updates_per_s"] for r in c[3]["runs"] if r.get("updates_per_s")]
            if rates:
                rate = statistics.mean(rates)
                hours = steps / rate / 3600
                evidence += (f"; at the paper's {steps:,} steps a run would take about {hours:.0f} h on the CPU "
                             f"these runs were made on ({rate:.0f} updates/s measured in them, one update per "
                             "step)")  # fmt: skip
        out.append(f"| Raw-grid DDPG converges at {grid} | {verdict} | {evidence} |")
    if (c := converged("ddpg_raw_grid40")) is not None:
        verdict = ("holds" if c[2] >= paper_budget else "holds (at this budget)") if c[0] == 0 else "does not hold"
        out.append(f"| Raw-grid DDPG does not converge at 40×40 | {verdict} | {within(c)} |")
    if (c := converged("ddpg_paper_grid40")) is not None:
        short = "" if c[2] >= paper_budget else " (at this budget)"
        verdict = "holds" if c[0] == c[1] else ("partly" if c[0] else f"does not hold{short}")
        raw = converged("ddpg_raw_grid40")
        budget = ("" if raw is None else ", the same budget as the raw grid" if raw[2] == c[2]
                  else f" (the raw 40×40 grid's runs: {raw[2]:,} frames so far)")  # fmt: skip
        out.append(f"| The AE state makes 40×40 converge | {verdict} | {within(c)}{budget} |")
    paper = learned.get(DYNAMIC[0][0])
    if paper:
        ours, straight = mean_success(paper, speed_suite(0.0)), baseline_success(baselines, speed_suite(0.0), STRAIGHT)
        if ours is not None and straight is not None:
            verdict = "holds" if ours > straight else "does not hold"
            out.append(f"| The AE features let the policy avoid obstacles | {verdict} | static maps (v_max 0): the "
                       f"paper's configuration succeeds on {ours:.1%} of episodes, heading straight at the target on "
                       f"{straight:.1%} |")  # fmt: skip
        fast = mean_success(paper, speed_suite(1.0))
        straight_fast = baseline_success(baselines, speed_suite(1.0), STRAIGHT)
        if fast is not None and straight_fast is not None:
            verdict = "holds" if fast > straight_fast else "does not hold"
            out.append(f"| It handles moving obstacles (up to 1 m/s) | {verdict} | v_max 1 m/s: {fast:.1%} success "
                       f"against the straight line's {straight_fast:.1%} |")  # fmt: skip
    paper_p99 = p99_ms.get(PAPER_POLICY)
    if paper_p99 is not None:
        # The claim is about the paper's network; the slowest learned planner (ours, shielded) is shown beside it.
        verdict = "holds" if paper_p99 < PAPER_LIMIT_S * 1000 else "does not hold"
        slowest = max(p99_ms, key=p99_ms.get)
        out.append(f"| Inference under 0.07 s, fast enough for 1 m/s obstacles | {verdict} | the paper's network "
                   f"({PAPER_POLICY}): p99 {paper_p99:.2f} ms per decision for one robot on this CPU; the slowest "
                   f"learned planner, {slowest}: p99 {p99_ms[slowest]:.2f} ms "
                   f"({against_limit(p99_ms[slowest])}) |")  # fmt: skip
    for label, _, final in DYNAMIC[1:]:
        runs = learned.get(label)
        for variant in ("", "+shield") if runs else ():
            cells = []
            for speed in SPEEDS:
                mine = mean_success(runs, speed_suite(speed), variant)
                best = best_classical(baselines, speed_suite(speed), variant)
                if mine is not None and best is not None:
                    cells.append((speed, mine, best, oracle_success(baselines, speed_suite(speed))))
            if not cells:
                continue
            alone = ", the planner alone" if final == "forecast" else ", the network alone"  # a search, not a network
            what = label + (" behind the safety shield" if variant else alone)
            moving = [(m, b[1]) for speed, m, b, _ in cells if speed > 0]
            above = sum(m > b for m, b in moving)
            verdict = ("above the best classical planner with the same help at every speed" if above == len(moving)
                       else f"not above the best classical planner with the same help ({above} of {len(moving)} "
                       "moving speeds)")  # fmt: skip
            text = "; ".join(f"{speed:g} m/s {m:.1%} vs {b[1]:.1%} ({shown(b[0])})" + ("" if o is None else
                             f", oracle {o:.1%}") for speed, m, b, o in cells)  # fmt: skip
            out.append(f"| (beyond the paper) {what}: does learning beat the best classical planner given the same "
                       f"help? | {verdict} | success, mean of seeds, on the same episodes: {text} |")  # fmt: skip
    return out


def pictures(root: Path, folder: str, names: list[str]) -> list[str]:
    """Image links (and a blank line) for the PNGs that exist; nothing for none."""
    found = [f"![{Path(n).stem}]({folder}/{n})" for n in names if (root / folder / n).is_file()]
    return [*found, ""] if found else []


def render(root: Path = ROOT) -> str:
    rows = table1_rows(root)
    learned, baselines = dynamic_results(root)
    inference, p99 = inference_lines(root)
    perf = read_json(root / "performance" / "side_by_side.json")
    facts = None if perf is None else perf["machine"]
    hardware = "the project's CPU machine"
    if facts is not None:
        hardware = f"{facts['cpu']}, {facts['cores']} cores, torch {facts['torch']}"
    script = (root / "run.sh").read_text().rstrip() if (root / "run.sh").is_file() else ""
    curves = [curves_name(row["group"]) for row in rows]
    out = [
        "# sota_runs: the paper's experiments, reproduced side by side", "",
        "Generated by `python -m aenav.reports.paper` from the run outputs in this folder (a test checks that it "
        "regenerates this file exactly); every run was made by `bash sota_runs/run.sh` (listed at the end) on the "
        f"code as committed, on {hardware}: one torch thread per training run, two runs at a time, the benchmarks "
        "alone. The paper's figures are quoted from the paper.", "",
        "## 1. Table 1: convergence against grid size", "",
        "Converged = the first of 3 evaluations in a row at ≥ 90 % success on 200 held-out episodes (deterministic "
        "policy), evaluated every so many frames (in brackets); time, steps and episodes are read there (mean, "
        "min–max over the seeds that converged). Final success = the last of those evaluations. One gradient "
        "update per env step, as in the paper; the frame budget is what this 2-core CPU allows (the paper's runs "
        "took up to 5.8M steps). The paper's time column is printed in seconds; for 462,815 steps only hours are "
        "plausible.", "",
        "`python train.py -m experiment=table1 obs=raw env=grid10,grid20,grid40 seed=0,1,2` and "
        "`python train.py -m experiment=table1 obs=paper env=grid40 seed=0,1,2` (the two local-view rows: "
        "`sota_runs/navigation/run.sh final`; the two route rows: `sota_runs/navigation/run.sh route`).", "",
        *table1(rows), "",
        "## 2. Figures 3 and 4: convergence curves per grid", "",
        "Evaluation success and steps per episode (200 held-out episodes) against training episodes, mean and "
        "min–max over the seeds (`python -m aenav.plots curves <run dirs>`); the local-view curves are in "
        "`navigation/`.", "",
        *pictures(root, "table1", curves),
        "## 3. The autoencoder", "",
        *ae_section(root),
        "## 4. Figure 7: paths on random maps", "",
        "Six random static 40×40 maps; the paper's configuration, the best configuration and replanning A*, with "
        "the A* reference path dashed.", "",
        *pictures(root, "figures", ["fig7_paths.png"]),
        "## 5. The dynamic environment", "",
        "`python -m aenav.evaluate --suites speeds --episodes 1000`: the same 1000 episodes per speed for every "
        "policy (obstacle speeds uniform in [0, v_max]); learned policies as mean (min–max) over 3 seeds. Every "
        "classical planner appears bare and behind the same shield (`+ shield`); the oracle *(privileged)* is "
        "handed the true obstacle tracks, so its success is the share of episodes any planner can solve.", "",
        *dynamic_table(learned, baselines), "",
        *pictures(root, "figures", ["dynamic_success.png"]),
        "## 6. Inference time", "", *inference, "",
        "## 7. Performance side by side", "", *performance_lines(root),
        "## 8. Verdict", "", *verdicts(rows, learned, baselines, p99), "",
        "## Other folders", "",
        "- `benchmarks/`: env, autoencoder, DDPG-update and inference speed (`python -m aenav.bench.<name>`).",
        "- `baselines/<planner>/`: every classical planner (straight line, replanning A*, the potential field, the "
        "predictive space-time planner), bare and behind the same shield, and the privileged oracle, on the "
        "`static`, `moving` and `movingai` suites (1000 episodes each; `bash baselines/run.sh`); "
        "`dynamic/baselines/<planner>/`: the same on the `speeds` suites.",
        "- `navigation/`: the configuration that navigates, its ablation and final evaluation (its own generated "
        "README), and the committed planners `final/<static|moving>/seed<k>/agent.pt`.",
        "- `paper_ddpg_ae_48k/`: an earlier single-seed run of the paper's configuration at 48,000 frames.", "",
    ]  # fmt: skip
    if script:
        out += ["## Commands (`sota_runs/run.sh`)", "", "```bash", script, "```", ""]
    table1_script = root / "table1" / "run.sh"
    if table1_script.is_file():
        out += ["`sota_runs/table1/run.sh` (the same multiruns, split in two to keep both cores busy):", "",
                "```bash", table1_script.read_text().rstrip(), "```", ""]  # fmt: skip
    return "\n".join(out)


def main(argv: list[str] | None = None) -> None:
    report_main("aenav.reports.paper", __doc__, ROOT, render, argv)


if __name__ == "__main__":
    main()
