"""The batch decision's cheaper paths against the paths they replaced, timed in turns in one process.

    python sota_runs/benchmarks/passes/run.py [--threads 2] [--rounds 5]   # -> passes/passes.{md,json}

"before": the tracker refines all of its parents in one pass (``aenav.shield.tracked.REFINE_PARENTS`` = every
parent) and the forecaster makes its window's inputs on the whole map, then cuts them (the path that a velocity
bank still takes); "after": the code as it is (passes of 2,048 parents, the window's inputs from the window's
frames). The host's speed drifts by tens of percent over minutes (compare an unchanged row of
``sota_runs/benchmarks/route/`` between two runs), so each round times both, one after the other, with
:func:`aenav.evaluation.metrics.latency` (what the inference benchmark runs): the table gives each figure's median
over the rounds, and the median of the rounds' ratios. Before timing, each row's headings are compared over a
batch's first decisions: the two paths decide the same.
"""

from __future__ import annotations

import shlex
import statistics
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from unittest import mock

import torch

import aenav.shield.tracked as tracked_module
from aenav.bench.common import allocator_settings, bench_args, command_line, machine, write_results
from aenav.evaluation.metrics import latency
from aenav.evaluation.policies import load_policy
from aenav.evaluation.rollout import decide
from aenav.forecast.model import ForecastNet
from aenav.task import NavConfig, NavTask

HERE = Path(__file__).resolve().parent
FORECAST = "sota_runs/navigation/final/forecast/seed0"
ROWS = {"forecast+shield": f"shield:forecast:{FORECAST}", "predictive_boxed+shield": "shield:predictive_boxed"}
"""Label -> policy spec, timed on moving maps (v_max 1 m/s); the classical one has no forecaster: the tracker alone."""
FIGURES = ("one_robot_p50_ms", "one_robot_p99_ms", "per_robot_at_1024_us")


@contextmanager
def path(name: str) -> Iterator[None]:
    """The code as it is ("after"), or with the paths it replaced ("before")."""
    if name == "after":
        yield
        return
    with mock.patch.object(tracked_module, "REFINE_PARENTS", sys.maxsize), \
         mock.patch.object(ForecastNet, "_window_features", ForecastNet._whole_map_features):  # fmt: skip
        yield


def headings(spec: str, decisions: int = 12, batch: int = 256) -> list[torch.Tensor]:
    """A batch's first ``decisions`` headings on moving maps (the episodes advancing as the benchmark's do)."""
    policy, config = load_policy(spec)[1], NavConfig(moving=True)
    task = NavTask(config, seed=0)
    state = task.reset(batch)
    policy.reset(state.batch_size)
    out = []
    for _ in range(decisions):
        out.append(decide(policy, state, config))
        state, result = task.step(state, out[-1])
        state = task.reset_rows(state, result.terminated | result.truncated)
    return out


def _flags(parser) -> None:
    parser.add_argument("--rounds", type=int, default=5, help="rounds, each timing both paths (default 5)")


def main(argv: list[str] | None = None) -> None:
    args, _ = bench_args("passes", __doc__, argv, extra=_flags)
    flags = shlex.join(sys.argv[1:] if argv is None else argv)
    command = " ".join([*allocator_settings(), "python sota_runs/benchmarks/passes/run.py", flags]).rstrip()
    if args.rounds < 1:
        raise SystemExit(f"--rounds must be a positive integer, got {args.rounds}")
    same = {}
    for label, spec in ROWS.items():
        with path("before"):
            old = headings(spec)
        same[label] = all(torch.equal(a, b) for a, b in zip(old, headings(spec), strict=True))
        print(f"{label}: the same headings before and after: {same[label]}", flush=True)
    runs: dict[str, dict[str, list[dict]]] = {label: {"before": [], "after": []} for label in ROWS}
    calls = 50 if args.quick else 200
    for round_ in range(args.rounds):
        for label, spec in ROWS.items():
            for name in ("before", "after"):
                with path(name):
                    runs[label][name].append(latency(load_policy(spec)[1], NavConfig(moving=True), calls=calls))
            after, before = runs[label]["after"][-1], runs[label]["before"][-1]
            print(f"round {round_ + 1} {label}: per robot at B = 1024 {before['per_robot_at_1024_us']:.0f} -> "
                  f"{after['per_robot_at_1024_us']:.0f} us", flush=True)  # fmt: skip
    facts = machine()
    lines = [
        "# The batch decision's cheaper paths against the paths they replaced",
        "",
        command_line(command, facts),
        "",
        'Moving maps (v_max 1 m/s). "before": the tracker\'s refinement in one pass over every parent, the '
        'forecaster\'s window inputs made on the whole map and then cut; "after": the code as committed. Each of '
        f"{args.rounds} rounds times both, one after the other, as the inference benchmark does (one robot: "
        f"{calls} calls; B = 1024: the median of its calls); each figure is the median over the rounds, each ratio "
        "the median of the rounds' ratios (after / before).",
        "",
        "| policy | same headings | figure | before | after | after / before |",
        "| --- | --- | --- | ---: | ---: | ---: |",
    ]
    for label in ROWS:
        for figure in FIGURES:
            before = [r[figure] for r in runs[label]["before"]]
            after = [r[figure] for r in runs[label]["after"]]
            ratio = statistics.median(a / b for a, b in zip(after, before, strict=True))
            lines.append(f"| {label} | {'yes' if same[label] else 'NO'} | {figure} | {statistics.median(before):.2f} "
                         f"| {statistics.median(after):.2f} | {ratio:.2f} |")  # fmt: skip
    payload = {"command": command, "machine": facts, "same_headings": same, "runs": runs}
    json_path, md_path = write_results("passes", payload, "\n".join(lines) + "\n", args.out or HERE)
    print(f"wrote {md_path} and {json_path}")


if __name__ == "__main__":
    main()
