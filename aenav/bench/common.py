"""Shared benchmark plumbing: timing by median of repeats, machine facts, table output."""

from __future__ import annotations

import argparse
import json
import os
import platform
import shlex
import statistics
import sys
import time
from collections.abc import Callable
from datetime import datetime, timezone
from pathlib import Path

import torch

from aenav.artifacts import output_dir

RESULTS_DIR = output_dir("benchmarks")


def bench_args(
    module: str, doc: str | None, argv: list[str] | None, extra: Callable[[argparse.ArgumentParser], None] | None = None
) -> tuple[argparse.Namespace, str]:
    """The benchmarks' shared flags (and a benchmark's own, added by ``extra``), with torch's
    thread count set from them, and the command line that reproduces the run (written next
    to its table)."""
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    if extra is not None:
        extra(parser)
    parser.add_argument("--threads", type=int, default=2, help="torch.set_num_threads (default 2)")
    parser.add_argument("--repeats", type=int, default=5, help="timings per figure; the median is reported")
    parser.add_argument("--quick", action="store_true", help="few calls per timing; for smoke runs")
    parser.add_argument("--out", default=None, help="output folder (default sota_runs/benchmarks)")
    args = parser.parse_args(argv)
    torch.set_num_threads(args.threads)
    return args, " ".join([*allocator_settings(), "python -m", module, shlex.join(argv)]).rstrip()


ALLOCATOR_VARIABLES = ("MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_", "GLIBC_TUNABLES", "LD_PRELOAD")
"""The environment that changes how the C allocator hands memory back and forth to the system: a batch
decision's time depends on it (``sota_runs/benchmarks/route_kept_memory/``)."""


def allocator_settings() -> list[str]:
    """The :data:`ALLOCATOR_VARIABLES` set in this process's environment, as ``NAME=value`` words: a
    timing's command line names them, since it reproduces only with them."""
    return [f"{name}={shlex.quote(os.environ[name])}" for name in ALLOCATOR_VARIABLES if name in os.environ]


def median_rate(run: Callable[[], None], items_per_call: int, calls: int, repeats: int, warmup: int = 3) -> dict:
    """Items/s of ``run`` as the median over ``repeats`` timings of ``calls`` calls each."""
    for _ in range(warmup):
        run()
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        for _ in range(calls):
            run()
        rates.append(items_per_call * calls / (time.perf_counter() - start))
    return {"median": statistics.median(rates), "min": min(rates), "max": max(rates), "repeats": repeats}


def interleaved_rates(
    runs: dict[str, Callable[[], None]], items_per_call: int, calls: int, repeats: int, warmup: int = 3
) -> dict[str, dict]:
    """Like :func:`median_rate` for several implementations, timed in turns (A, B, A, B …)
    so that a shared, noisy machine slows them alike; ``rates`` keeps each round's figure, in
    order, for ratios taken within a round (:func:`paired_ratio`)."""
    for run in runs.values():
        for _ in range(warmup):
            run()
    rates: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(repeats):
        for name, run in runs.items():
            start = time.perf_counter()
            for _ in range(calls):
                run()
            rates[name].append(items_per_call * calls / (time.perf_counter() - start))
    return {
        name: {"median": statistics.median(r), "min": min(r), "max": max(r), "repeats": repeats, "rates": r}
        for name, r in rates.items()
    }


def paired_ratio(a: dict, b: dict) -> float:
    """Median over the rounds of :func:`interleaved_rates` of a's rate / b's in the same round: timed
    seconds apart, the two share the machine's load of the moment, which a ratio of the two medians
    (taken from different rounds) does not cancel."""
    return statistics.median(x / y for x, y in zip(a["rates"], b["rates"], strict=True))


def machine() -> dict:
    """What a timing depends on. Machines of one kind differ by CPU generation (``cpu`` says
    "AMD EPYC" on all of them): the family and model, and the vector instructions torch's kernels
    run with, tell two runs' machines apart."""
    return {
        "cpu": _cpu(),
        "cores": os.cpu_count(),
        "torch": torch.__version__,
        "torch_threads": torch.get_num_threads(),
        "python": platform.python_version(),
        "date": datetime.now(timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
    }


def command_line(command: str, facts: dict) -> str:
    """A benchmark report's line under its title: the command and the :func:`machine` it ran on."""
    return (f"Command: `{command}` · {facts['cpu']} · {facts['cores']} cores · torch {facts['torch']} · "
            f"{facts['torch_threads']} torch threads · {facts['date']}")  # fmt: skip


def _cpu() -> str:
    """``"AMD EPYC (family 26, model 2; AVX512)"``: the first processor's entry in /proc/cpuinfo, where
    there is one, and torch's CPU capability."""
    fields: dict[str, str] = {}
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if not line.strip():
                break  # the first processor's block
            key, _, value = line.partition(":")
            fields.setdefault(key.strip(), value.strip())
    except OSError:
        pass
    name = fields.get("model name") or platform.processor() or platform.machine()
    generation = [f"{key.split()[-1]} {fields[key]}" for key in ("cpu family", "model") if key in fields]
    capability = torch.backends.cpu.get_cpu_capability()
    return f"{name} ({', '.join(generation)}; {capability})" if generation else f"{name} ({capability})"


def write_results(name: str, payload: dict, markdown: str, out_dir: Path | None = None) -> tuple[Path, Path]:
    out_dir = Path(out_dir) if out_dir is not None else RESULTS_DIR
    out_dir.mkdir(parents=True, exist_ok=True)
    json_path, md_path = out_dir / f"{name}.json", out_dir / f"{name}.md"
    json_path.write_text(json.dumps(payload, indent=2) + "\n")
    md_path.write_text(markdown)
    return json_path, md_path
