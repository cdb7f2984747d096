"""Robot-steps/s of the task core, of ``NavEnv`` and of the Gymnasium env in a Python loop.

    python -m aenav.bench.env_throughput            # full table -> sota_runs/benchmarks/
    python -m aenav.bench.env_throughput --quick    # a smoke run

Rows: ``core`` is :meth:`NavTask.step` alone; ``NavEnv.step`` adds the TorchRL
wrapper (TensorDicts in and out); ``NavEnv rollout`` is ``step_and_maybe_reset``
with random headings, so it includes the partial resets of finished episodes
(random headings end episodes after a few steps: a worst case for resets). The
Gymnasium env is stepped one robot at a time in a plain loop, resetting on done.
Each figure is the median of ``--repeats`` timings.
"""

from __future__ import annotations

from aenav.bench.common import bench_args, command_line, machine, write_results
from aenav.bench.env_workloads import bench_core, bench_env_rollout, bench_env_step, bench_gym

BATCHES = (1, 64, 1024, 4096)


def calls_for(batch: int, quick: bool) -> int:
    base = 400 if batch <= 64 else (100 if batch <= 1024 else 40)
    return max(base // 10, 3) if quick else base


def main(argv: list[str] | None = None) -> None:
    args, command = bench_args("aenav.bench.env_throughput", __doc__, argv)
    repeats = 1 if args.quick else args.repeats
    rows = []
    for moving in (False, True):
        kind = "moving" if moving else "static"
        for batch in BATCHES:
            calls = calls_for(batch, args.quick)
            for name, fn in (
                ("core", bench_core),
                ("NavEnv.step", bench_env_step),
                ("NavEnv rollout", bench_env_rollout),
            ):
                result = fn(moving, batch, calls, repeats)
                rows.append({"maps": kind, "impl": name, "batch": batch, **result})
                print(f"{kind:7s} {name:15s} B={batch:5d}: {result['median']:>13,.0f} robot-steps/s", flush=True)
        result = bench_gym(moving, calls_for(1, args.quick) * 5, repeats)
        rows.append({"maps": kind, "impl": "Gymnasium loop", "batch": 1, **result})
        print(f"{kind:7s} {'Gymnasium loop':15s} B=    1: {result['median']:>13,.0f} robot-steps/s", flush=True)

    def rate(maps: str, impl: str, batch: int) -> float:
        return next(r["median"] for r in rows if r["maps"] == maps and r["impl"] == impl and r["batch"] == batch)

    ratios = {maps: rate(maps, "NavEnv.step", 4096) / rate(maps, "Gymnasium loop", 1) for maps in ("static", "moving")}
    facts = machine()
    lines = [
        "# Env throughput (robot-steps/s)",
        "",
        command_line(command, facts),
        "",
        f"Median of {repeats} timings; min–max in brackets. `core` = `NavTask.step`; `NavEnv.step` = the TorchRL "
        "env without resets; `NavEnv rollout` = `step_and_maybe_reset` with random headings (episodes end after a "
        "few steps, so partial resets are frequent); Gymnasium = one robot in a Python loop with resets.",
        "",
        "| maps | implementation | B | robot-steps/s | range |",
        "| --- | --- | ---: | ---: | --- |",
    ]
    for r in rows:
        lines.append(
            f"| {r['maps']} | {r['impl']} | {r['batch']} | {r['median']:,.0f} | {r['min']:,.0f}–{r['max']:,.0f} |"
        )
    lines += [
        "",
        f"`NavEnv.step` at B = 4096 vs the Gymnasium loop: {ratios['static']:,.0f}× (static), "
        f"{ratios['moving']:,.0f}× (moving).",
        "",
    ]
    payload = {"command": command, "machine": facts, "rows": rows, "ratio_navenv4096_vs_gym": ratios}
    json_path, md_path = write_results("env_throughput", payload, "\n".join(lines), args.out)
    print(f"wrote {md_path} and {json_path}")


if __name__ == "__main__":
    main()
