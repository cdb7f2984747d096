"""Where a planner's decision time goes: the inclusive wall time of each of its parts, per decision.

    python -m aenav.bench.planner_parts --moving "forecast+shield=shield:forecast:RUN_DIR"
    python -m aenav.bench.planner_parts --policy "route_td3+shield=shield:agent.pt"

Each policy (any ``aenav evaluate --policy`` spec) is driven as :func:`aenav.evaluation.metrics.latency`
drives it (``--moving``: v_max 1 m/s, the episodes advancing between calls), one robot and a batch
of 1024, while the functions of :data:`PARTS` are wrapped in timers. A part's time is counted under
the chain of parts that called it (the search's step rule apart from the shield's), so a row includes
the rows of its chain below it, and "rest" is what none of them covers. The timers add two clock
reads per call, so the total is a little above :mod:`aenav.bench.inference`'s figures: this table says
where the time goes, that one how much there is. It also counts the tensor ops that each part dispatches
for one robot (an untimed pass, :class:`OpCount`): a small-op decision's time follows them, and unlike a
time, a busy machine does not change them.
"""

from __future__ import annotations

import functools
import importlib
import sys
import time
from collections import defaultdict
from collections.abc import Callable, Iterator
from contextlib import contextmanager

from torch.utils._python_dispatch import TorchDispatchMode

from aenav.bench.common import bench_args, command_line, machine, write_results
from aenav.evaluation.metrics import BATCH_BUDGET_S, timed_calls
from aenav.evaluation.policies import add_track_bins, load_policy
from aenav.task import NavConfig, NavTask

PARTS = (
    ("forecaster", "aenav.forecast.model", "ForecastNet.probabilities"),
    ("forecaster around", "aenav.forecast.model", "ForecastNet.probabilities_around"),
    ("bounds", "aenav.shield.history", "GridHistory.bounds_around"),
    ("reachable", "aenav.shield.reachable", "reachable"),
    ("track", "aenav.shield.tracked", "track"),
    ("binned track", "aenav.shield.binned", "track_binned"),
    ("paint tracks", "aenav.shield.tracked", "Tracks.bound"),
    ("distance field", "aenav.planners.astar", "FieldCache.get"),
    ("search", "aenav.planners.search", "search_headings"),
    ("network", "aenav.policy", "Policy.act"),
    ("shield", "aenav.shield.filter", "HeadingFilter.filter"),
    ("step rule", "aenav.task.core", "NavTask.move_robot"),
    ("windows", "aenav.task.window", "window_around"),
)
"""(label, module, qualified name): the planners' parts that a profile showed to matter."""


ROOT = ("decision", "aenav.evaluation.rollout", "decide")
"""What the parts are counted in: a decision (the env's untimed step between decisions uses the step rule too)."""


class Tally:
    """Seconds and calls per chain of parts within a decision (``("shield", "bounds")``: the shield's bounds)."""

    def __init__(self) -> None:
        self.stack: list[str] = []
        self.active = False
        self.seconds: dict[tuple[str, ...], float] = defaultdict(float)
        self.calls: dict[tuple[str, ...], int] = defaultdict(int)

    def clear(self) -> None:
        self.seconds.clear()
        self.calls.clear()

    def wrap(self, label: str, fn: Callable) -> Callable:
        @functools.wraps(fn)
        def timed(*args, **kwargs):
            if not self.active:
                return fn(*args, **kwargs)
            self.stack.append(label)
            chain = tuple(self.stack)
            start = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.seconds[chain] += time.perf_counter() - start
                self.calls[chain] += 1
                self.stack.pop()

        return timed

    def root(self, fn: Callable) -> Callable:
        """``fn`` (:data:`ROOT`) marking a decision: the parts are counted only while it runs."""

        @functools.wraps(fn)
        def decision(*args, **kwargs):
            self.active = True
            try:
                return fn(*args, **kwargs)
            finally:
                self.active = False

        return decision


@contextmanager
def timing(tally: Tally) -> Iterator[None]:
    """:data:`PARTS` wrapped in ``tally``'s timers, wherever they are defined or imported (a
    function imported by name lives on in its importer's namespace too), restored on exit."""
    patched: list[tuple[object, str, object]] = []
    try:
        for part in (ROOT, *PARTS):
            label, module_name, qualname = part
            owner: object = importlib.import_module(module_name)
            *path, name = qualname.split(".")
            for attr in path:
                owner = getattr(owner, attr)
            original = owner.__dict__[name]
            timed = tally.root(original) if part == ROOT else tally.wrap(label, original)
            homes = [owner] if path else [m for k, m in list(sys.modules.items())
                                          if k.startswith("aenav") and getattr(m, name, None) is original]  # fmt: skip
            for home in homes:
                patched.append((home, name, original))
                setattr(home, name, timed)
        yield
    finally:
        for home, name, original in reversed(patched):
            setattr(home, name, original)


def profile(policy, config: NavConfig, batch: int, calls: int, budget_s: float = float("inf")) -> dict:
    """Per chain of parts, ms per decision and calls per decision, over ``calls`` timed decisions."""
    tally = Tally()
    task = NavTask(config, seed=0)
    with timing(tally):
        seconds = timed_calls(policy, task, config, batch, calls, warmup=5 if batch == 1 else 2,
                              budget_s=budget_s, on_timed=tally.clear)  # fmt: skip
    decisions = len(seconds)
    rows = {" > ".join(chain): {"ms_per_decision": s * 1e3 / decisions,
                                "calls_per_decision": tally.calls[chain] / decisions}
            for chain, s in sorted(tally.seconds.items())}  # fmt: skip
    return {"decisions": decisions, "ms_per_decision": float(seconds.mean() * 1e3), "parts": rows}


class OpCount(TorchDispatchMode):
    """The tensor ops dispatched within a decision, per chain of parts of ``tally`` (``()``: the whole
    decision): what one robot's time follows, as a count that a busy machine does not change."""

    def __init__(self, tally: Tally) -> None:
        super().__init__()
        self.tally = tally
        self.ops: dict[tuple[str, ...], int] = defaultdict(int)

    def __torch_dispatch__(self, func, types, args=(), kwargs=None):
        if self.tally.active:
            stack = self.tally.stack
            for i in range(len(stack) + 1):
                self.ops[tuple(stack[:i])] += 1
        return func(*args, **(kwargs or {}))


def count_ops(policy, config: NavConfig, calls: int) -> dict[str, float]:
    """Tensor ops per decision of one robot, per chain of parts ("": the whole decision), over ``calls``
    decisions of the episodes that :func:`profile` times (an untimed pass: counting slows every op)."""
    tally = Tally()
    counter = OpCount(tally)
    with timing(tally), counter:
        timed_calls(policy, NavTask(config, seed=0), config, 1, calls, warmup=5, on_timed=counter.ops.clear)
    return {" > ".join(chain): n / calls for chain, n in sorted(counter.ops.items())}


def _table(one: dict, many: dict, batch: int) -> list[str]:
    """The parts as a tree, each chain under its caller, with a "rest" row under each part that has parts."""
    chains = {*one["parts"], *many["parts"]}

    def ms(run: dict, chain: tuple[str, ...]) -> float:
        return run["parts"].get(" > ".join(chain), {}).get("ms_per_decision", 0.0) if chain else run["ms_per_decision"]

    def ops(chain: tuple[str, ...]) -> float:
        return one["ops_per_decision"].get(" > ".join(chain), 0.0)

    def row(label: str, a: float, b: float, calls: str, count: float) -> str:
        share_a, share_b = 100 * a / one["ms_per_decision"], 100 * b / many["ms_per_decision"]
        per_robot = b * 1e3 / batch
        return f"| {label} | {a:.3f} | {share_a:.0f}% | {calls} | {count:.0f} | {per_robot:.1f} | {share_b:.0f}% |"

    def emit(chain: tuple[str, ...]) -> list[str]:
        key = " > ".join(chain)
        calls = f"{one['parts'][key]['calls_per_decision']:.1f}" if key in one["parts"] else "1" if not chain else "0"
        out = [row(" › ".join(chain) or "decision", ms(one, chain), ms(many, chain), calls, ops(chain))]
        children = sorted(tuple(c.split(" > ")) for c in chains if tuple(c.split(" > "))[:-1] == chain)
        for child in children:
            out += emit(child)
        if children:
            rest_a = ms(one, chain) - sum(ms(one, c) for c in children)
            rest_b = ms(many, chain) - sum(ms(many, c) for c in children)
            rest_ops = ops(chain) - sum(ops(c) for c in children)
            out.append(row(" › ".join((*chain, "rest")), rest_a, rest_b, "", rest_ops))
        return out

    return emit(())


def _flags(parser) -> None:
    parser.add_argument("--policy", action="append", default=[], metavar="LABEL=SPEC",
                        help="profile this policy on static maps (repeatable)")  # fmt: skip
    parser.add_argument("--moving", action="append", default=[], metavar="LABEL=SPEC",
                        help="profile this policy on moving maps, v_max 1 m/s (repeatable)")  # fmt: skip
    parser.add_argument("--batch", type=int, default=1024, help="robots of the batch profile (default 1024)")
    add_track_bins(parser)  # the specs' bound, as aenav evaluate's


def main(argv: list[str] | None = None) -> None:
    args, command = bench_args("aenav.bench.planner_parts", __doc__, argv, extra=_flags)
    runs = []
    for flag, specs, moving in (("--policy", args.policy, False), ("--moving", args.moving, True)):
        for spec in specs:
            label, sep, path = spec.partition("=")
            if not sep or not label or not path:
                raise SystemExit(f"{flag} must be LABEL=SPEC, got {spec!r}")
            runs.append((label, load_policy(path, track_bins=args.track_bins)[1], moving))
    if not runs:
        raise SystemExit("nothing to profile: give --policy or --moving")
    if args.batch < 1:
        raise SystemExit(f"--batch must be a positive integer, got {args.batch}")
    calls = 50 if args.quick else 500
    facts, results, lines = machine(), {}, []
    for label, policy, moving in runs:
        config = NavConfig(moving=moving)
        one = profile(policy, config, 1, calls)
        one["ops_per_decision"] = count_ops(policy, config, max(calls // 10, 5))
        many = profile(policy, config, args.batch, max(calls // 10, 3), budget_s=BATCH_BUDGET_S)
        results[label] = {"moving": moving, "one_robot": one, f"batch_{args.batch}": many}
        per_robot = many["ms_per_decision"] * 1e3 / args.batch
        print(f"{label}: {one['ms_per_decision']:.2f} ms per decision for one robot, "
              f"{per_robot:.1f} µs per robot at B = {args.batch}", flush=True)  # fmt: skip
        lines += [
            f"## {label}{', moving maps (v_max 1 m/s)' if moving else ', static maps'}",
            "",
            f"One robot: mean of {one['decisions']} decisions; B = {args.batch}: mean of {many['decisions']}.",
            "",
            f"| part | one robot (ms per decision) | share | calls per decision | tensor ops per decision "
            f"| B = {args.batch} (µs per robot) | share |",
            "| --- | ---: | ---: | ---: | ---: | ---: | ---: |",
            *_table(one, many, args.batch),
            "",
        ]
    header = [
        "# Where a planner's decision time goes",
        "",
        command_line(command, facts),
        "",
        "Inclusive wall time of each part, counted under the parts that called it (`shield › bounds`: the "
        "bounds that the shield asks for; a row includes the rows of its chain below it, and `› rest` is what "
        "none of them covers). Tensor ops: those dispatched per one-robot decision, counted in an untimed "
        "pass of the same episodes (one robot's time follows them, and a busy machine does not change them).",
        "",
    ]
    json_path, md_path = write_results("planner_parts", {"command": command, "machine": facts, "runs": results},
                                       "\n".join(header + lines), args.out)  # fmt: skip
    print(f"wrote {md_path} and {json_path}")


if __name__ == "__main__":
    main()
