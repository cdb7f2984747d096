"""A classical lever (issue 15): the ``predictive`` planner ranking its search's nodes by risk too
(``PredictivePlanner(risk=λ)``: λ metres times the share of the 3×3 cells around a node where an
obstacle can be one step later). Its failures at 1 m/s are collisions, none are timeouts
(``sota_runs/baselines/predictive/eval.json``), so the question is whether keeping room to dodge
buys more than it costs in path length.

    python sota_runs/navigation/levers/predictive_risk/run.py   # -> predictive_risk/eval.{md,json}

Tuned on training-like episodes: env seeds 7 and 8 (small integers, as training envs use), never the
evaluation suites' seeds nor the MovingAI maps. Every λ runs on the same episodes (same seed, same
obstacles); one thread.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from functools import partial
from pathlib import Path

import torch

from aenav.evaluation.metrics import latency
from aenav.evaluation.rollout import rollout
from aenav.planners import PredictivePlanner
from aenav.shield import SafetyShield
from aenav.task import NavConfig, NavTask

RISKS = (0.0, 0.25, 0.5, 1.0)
SHIELDED = (0.0, 0.5)
SPEEDS = (0.5, 1.0)
SEEDS = (7, 8)
EPISODES = 1000


def rates(planner, speed: float, seed: int) -> dict[str, float]:
    episodes = rollout(NavTask(NavConfig(moving=True, v_max=speed), seed=seed), planner, EPISODES,
                       record_obstacles=False)  # fmt: skip
    return {k: round(v, 4) for k, v in episodes.rates().items()}


def table_row(row: dict) -> str:
    """A row's table line: planner, speed, success (collision) per seed, and the mean success (no closing bar)."""
    cells = [f"{100 * r['success']:.1f} ({100 * r['collision']:.1f})" for r in row["seeds"].values()]
    mean = 100 * sum(r["success"] for r in row["seeds"].values()) / len(row["seeds"])
    return f"| {row['planner']} | {row['speed']:g} | " + " | ".join(cells) + f" | {mean:.1f}"


def committed_shield(planner) -> SafetyShield:
    """The shield these levers were measured with: three grids (``SafetyShield``'s default before it tracked)."""
    return SafetyShield(planner, depth=3)


def timed_row(name: str, planner, shielded: bool, speed: float, seeds: tuple[int, ...] = SEEDS) -> dict:
    """One row of a lever that times its rows: ``planner`` (behind the committed shield when
    ``shielded``) on every seed's episodes at ``speed``."""
    name += "+shield" if shielded else ""
    clock = time.time()
    policy = committed_shield(planner) if shielded else planner
    per_seed = {seed: rates(policy, speed, seed) for seed in seeds}
    print(name, speed, {s: r["success"] for s, r in per_seed.items()}, flush=True)
    return {"planner": name, "speed": speed, "seeds": per_seed, "seconds": round(time.time() - clock)}


def named_row(make, name: str, speed: float, seeds: tuple[int, ...] = SEEDS) -> dict:
    """One row of a lever whose rows are named policies (``make(name)``, bare: a shield is the name's), in a
    worker of its own (one thread): ``partial(named_row, make)`` is such a lever's ``run_row`` (``seeds=``: on
    other env seeds' episodes than the levers' two)."""
    torch.set_num_threads(1)
    return timed_row(name, make(name), False, speed, seeds) | {"planner": name}


def parse_jobs(doc: str) -> int:
    """``--jobs``, for a lever that runs its rows side by side (one process and thread each)."""
    parser = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    parser.add_argument("--jobs", type=int, default=1, help="rows run at once, one process and thread each")
    jobs = parser.parse_args().jobs
    if jobs < 1:
        parser.error(f"--jobs must be ≥ 1, got {jobs}")
    return jobs


def write_lever(out: Path, title: str, result: dict, lines: list[str]) -> None:
    """A lever's results: ``eval.json`` (``result``) and ``eval.md`` (``# title``, then ``lines``)."""
    (out / "eval.json").write_text(json.dumps(result, indent=1))
    (out / "eval.md").write_text("\n".join([f"# {title}", "", *lines]) + "\n")


def write_latency(out: Path, command: str, title: str, makers: dict, config: NavConfig | None = None) -> None:
    """A lever's ``--latency``: each row's ``aenav.evaluation.metrics.latency`` on ``config``'s maps (None: moving
    at 1 m/s; ``makers``: name to a function making its policy; one thread, 200 one-robot calls), to ``out``'s
    ``latency.{json,md}``."""
    torch.set_num_threads(1)
    config = NavConfig(moving=True) if config is None else config
    maps = f"at {config.v_max:g} m/s" if config.moving else "on static maps"
    rows = {}
    for name, make in makers.items():
        rows[name] = latency(make(), config, calls=200)
        print(name, rows[name], flush=True)
    (out / "latency.json").write_text(json.dumps({"command": command, "rows": rows}, indent=1))
    lines = [f"# {title}", "",
             f"`{command}` (torch {torch.__version__}, one thread; `aenav.evaluation.metrics.latency` {maps}, "
             "200 one-robot calls; nothing else running on this shared 2-core machine).", "",
             "| planner | one robot p50 (ms) | one robot p99 (ms) | per robot at B = 1024 (µs) |",
             "| --- | ---: | ---: | ---: |",
             *(f"| {name} | {v['one_robot_p50_ms']:.2f} | {v['one_robot_p99_ms']:.2f} | "
               f"{v['per_robot_at_1024_us']:.0f} |" for name, v in rows.items())]  # fmt: skip
    (out / "latency.md").write_text("\n".join(lines) + "\n")


def run_side_by_side(run_row, keys: list[tuple], jobs: int, each) -> None:
    """``run_row(*key)`` for every key, ``jobs`` processes at a time; ``each(key, row)`` in the keys' order,
    as soon as a row and those before it are in (a lever writes after each: a stopped run keeps them)."""
    with ProcessPoolExecutor(jobs) as pool:
        futures = [(key, pool.submit(run_row, *key)) for key in keys]
        for key, future in futures:
            each(key, future.result())


def run_resumable(out: Path, command: str, title: str, order: list[tuple], run_row, jobs: int, *, note: str,
                  shield: str, forecast: str, seeds: tuple[int, ...] = SEEDS, extra=None) -> None:  # fmt: skip
    """Every ``(name, speed)`` of ``order`` by ``run_row`` (on ``seeds``' episodes), ``jobs`` at a time, written
    to ``out``'s ``eval.{json,md}`` after each row. The rows of an earlier run there (same episodes and
    forecaster) are kept with their own seconds, and only the rest is measured. ``extra(rows)``: lines
    added below the table."""
    done: dict[tuple, dict] = {}
    if (out / "eval.json").exists():
        kept = json.loads((out / "eval.json").read_text())
        same = kept.get("episodes") == EPISODES and kept.get("forecast") == forecast
        if same and kept.get("seeds", list(SEEDS)) == list(seeds):
            done = {(r["planner"], r["speed"]): r for r in kept["rows"] if (r["planner"], r["speed"]) in order}
    started = time.time()

    def each(key: tuple, row: dict) -> None:
        done[key] = row
        rows = [done[key] for key in order if key in done]
        result = {"command": command, "episodes": EPISODES, "forecast": forecast, "rows": rows}
        if seeds != SEEDS:
            result["seeds"] = list(seeds)
        lines = timed_table(command, time.time() - started, rows, note, shield=shield, seeds=seeds)
        lines += extra(rows) if extra is not None else []
        write_lever(out, title, result, lines)

    row = run_row if seeds == SEEDS else partial(run_row, seeds=seeds)  # such a lever's run_row is named_row's
    run_side_by_side(row, [key for key in order if key not in done], jobs, each)


def resumable_main(doc: str, script: str, title: str, order: list[tuple], run_row, *, shield: str, forecast: str,
                   timings=None, seeds: tuple[int, ...] = SEEDS, extra=None) -> None:  # fmt: skip
    """The command line of a lever (``script``: its ``run.py``) whose rows of ``order`` :func:`run_resumable`
    runs, ``--jobs`` at a time, on ``seeds``' episodes; ``--latency`` runs its ``timings``
    instead, where it has them. ``extra(rows)``: lines the lever adds below its table."""
    if timings is not None and "--latency" in sys.argv[1:]:
        timings()
        return
    jobs = parse_jobs(doc)
    out = Path(script).resolve().parent
    command = f"python {(out / 'run.py').relative_to(Path(__file__).resolve().parents[4])}"
    note = f"Forecaster `{forecast}/forecast.pt`; {jobs} row(s) at a time. "
    run_resumable(out, command, title, order, run_row, jobs, note=note, shield=shield, forecast=forecast,
                  seeds=seeds, extra=extra)  # fmt: skip
    print(f"wrote {out / 'eval.md'}", file=sys.stderr)


COMMITTED_SHIELD = "the shield is the committed one (three grids), the same help for every planner"


def timed_table(command: str, seconds: float, rows: list[dict], note: str = "", shield: str = COMMITTED_SHIELD,
                seeds: tuple[int, ...] = SEEDS) -> list[str]:  # fmt: skip
    """What a lever that times its rows writes under its title: the command, the episodes (``note``
    after them, ``shield`` says which one the shielded rows had), and a line per row with the seconds it took."""
    every = "both seeds" if len(seeds) == 2 else f"the {len(seeds)} seeds"
    return [
        f"`{command}` (torch {torch.__version__}, one thread, {seconds:.0f} s on a shared machine). "
        f"{EPISODES} episodes per env seed ({seed_list(seeds)}: training-like seeds, not the evaluation "
        f"suites), the same episodes for every row; {shield}. "
        f"{note}Success (collision) in %, per seed, and their mean; seconds for {every}.",
        "",
        "| planner | v_max (m/s) | " + " | ".join(f"seed {s}" for s in seeds) + " | mean success | seconds |",
        "| --- | ---: | " + " | ".join("---:" for _ in seeds) + " | ---: | ---: |",
        *(table_row(row) + f" | {row['seconds']} |" for row in rows),
    ]


def seed_list(seeds: tuple[int, ...]) -> str:
    """``"7, 8"``; a run of more than two consecutive seeds as ``"7–16"``."""
    if len(seeds) > 2 and list(seeds) == list(range(seeds[0], seeds[0] + len(seeds))):
        return f"{seeds[0]}–{seeds[-1]}"
    return ", ".join(map(str, seeds))


def main() -> None:
    torch.set_num_threads(1)
    out = Path(__file__).parent
    rows, started = [], time.time()
    for speed in SPEEDS:
        for shielded in (False, True):
            for risk in SHIELDED if shielded else RISKS:
                planner = PredictivePlanner(risk=risk)
                name = f"predictive(risk={risk:g})" + ("+shield" if shielded else "")
                policy = committed_shield(planner) if shielded else planner
                per_seed = {seed: rates(policy, speed, seed) for seed in SEEDS}
                rows.append({"planner": name, "speed": speed, "seeds": per_seed})
                print(name, speed, {s: r["success"] for s, r in per_seed.items()}, flush=True)
    command = "python sota_runs/navigation/levers/predictive_risk/run.py"
    (out / "eval.json").write_text(json.dumps({"command": command, "episodes": EPISODES, "rows": rows}, indent=1))
    lines = [
        "# The predictive planner with a risk term in its ranking",
        "",
        f"`{command}` (torch {torch.__version__}, one thread, {time.time() - started:.0f} s). {EPISODES} episodes "
        f"per env seed ({', '.join(map(str, SEEDS))}: training-like seeds, not the evaluation suites), the same "
        "episodes for every λ. Success (collision) in %, per seed, and their mean.",
        "",
        "| planner | v_max (m/s) | " + " | ".join(f"seed {s}" for s in SEEDS) + " | mean success |",
        "| --- | ---: | " + " | ".join("---:" for _ in SEEDS) + " | ---: |",
    ]
    lines += [table_row(row) + " |" for row in rows]
    (out / "eval.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {out / 'eval.md'}", file=sys.stderr)


if __name__ == "__main__":
    main()
