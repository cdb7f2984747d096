"""Planner inference latency: ``aenav.Policy`` (the paper's networks) and the classical planners.

    python -m aenav.bench.inference          # -> sota_runs/benchmarks/inference.{md,json}
    python -m aenav.bench.inference --policy "route_td3=sota_runs/navigation/final/route/seed0/agent.pt"

Wall time from observation tensors (grid, position, target) to headings, through the
Policy API: one robot (p50, p99 over 500 calls) and a batch of 1024 robots (per-robot
time and decisions/s), each the median over ``--repeats`` measurements. The Policy is
built from the paper's configuration with freshly initialised weights: latency does not
depend on the weights' values. ``--policy LABEL=PATH`` adds trained planners (``agent.pt``;
``shield:agent.pt`` behind the safety shield; any ``aenav evaluate --policy`` spec, such as
``forecast:RUN_DIR`` or ``predictive_tracked``, with ``--track-bins`` as there); ``--moving LABEL=PATH`` times
one on moving maps (v_max 1 m/s, the episodes advancing between calls), where the shield bounds the
obstacles' motion and looks ahead; ``--no-baselines`` times those alone. The space-time
planners (``predictive``, and the privileged ``oracle``, handed the true obstacle state) are timed
on static and on moving maps: on moving maps they predict (or, for the oracle, roll forward) the
obstacles at every call.
"""

from __future__ import annotations

import statistics
import tempfile
from pathlib import Path

from aenav.agents import AgentConfig, build_ddpg
from aenav.bench.common import bench_args, command_line, machine, write_results
from aenav.encoders.checkpoint import AECheckpoint
from aenav.encoders.config import AEConfig, ObsConfig
from aenav.encoders.training import build_model
from aenav.envs.factory import make_env
from aenav.evaluation.metrics import BATCH_BUDGET_S, latency
from aenav.evaluation.policies import add_track_bins, load_policy
from aenav.planners import AStarPlanner, OraclePlanner, PotentialField, PredictivePlanner, StraightLine
from aenav.policy import Policy, save_policy
from aenav.shield import SafetyShield
from aenav.task import NavConfig


def paper_policy(folder: Path) -> Policy:
    """The paper's agent (Tables 2–6) written and loaded as ``train.py`` and users do."""
    nav, obs, ae, agent_cfg = NavConfig(), ObsConfig(), AEConfig(), AgentConfig()
    checkpoint = AECheckpoint(build_model(ae), ae.identity())
    agent = build_ddpg(agent_cfg, make_env(nav, obs, checkpoint, batch_size=1))
    path = save_policy(folder / "agent.pt", agent.actor, env=nav, obs=obs, ae=ae, agent=agent_cfg,
                       checkpoint=checkpoint, summary={})  # fmt: skip
    return Policy.load(path)


def _flags(parser) -> None:
    parser.add_argument("--policy", action="append", default=[], metavar="LABEL=PATH",
                        help="also time this agent.pt under LABEL (repeatable)")  # fmt: skip
    parser.add_argument("--moving", action="append", default=[], metavar="LABEL=PATH",
                        help="also time this policy on moving maps (v_max 1 m/s): the shield does more")  # fmt: skip
    parser.add_argument("--no-baselines", action="store_true",
                        help="time only the --policy and --moving planners, not the baselines")  # fmt: skip
    add_track_bins(parser)  # the --policy and --moving specs' bound


def main(argv: list[str] | None = None) -> None:
    args, command = bench_args("aenav.bench.inference", __doc__, argv, extra=_flags)
    extra, moving = {}, {}
    flags = (("--policy", args.policy, extra, ""), ("--moving", args.moving, moving, ", moving maps"))
    for flag, specs, into, suffix in flags:
        for spec in specs:
            label, sep, path = spec.partition("=")
            if not sep or not label or not path:
                raise SystemExit(f"{flag} must be LABEL=PATH, got {spec!r}")
            policy = load_policy(path, track_bins=args.track_bins)[1]
            # "aenav.Policy (...)" only where it is one (maybe shielded); a planner spec keeps its label
            inner = policy.policy if isinstance(policy, SafetyShield) else policy
            into[f"aenav.Policy ({label}{suffix})" if isinstance(inner, Policy) else f"{label}{suffix}"] = policy
    calls = 50 if args.quick else 500
    if args.no_baselines and not (extra or moving):
        raise SystemExit("--no-baselines leaves nothing to time: add --policy or --moving")
    with tempfile.TemporaryDirectory() as folder:
        policies, moving_baselines = {}, {}
        if not args.no_baselines:
            policies = {
                "aenav.Policy (ddpg_ae)": paper_policy(Path(folder)),
                "straight": StraightLine(),
                "astar (replanning)": AStarPlanner(),
                "apf": PotentialField(),
                "predictive": PredictivePlanner(),
                "oracle (privileged)": OraclePlanner(),
            }
            moving_baselines = {"predictive, moving maps": PredictivePlanner(),
                                "oracle (privileged), moving maps": OraclePlanner()}  # fmt: skip
        policies.update(extra)
        moving = {**moving_baselines, **moving}
        policies.update(moving)
        repeats = 1 if args.quick else args.repeats
        # Each figure is the median over repeated measurements, taken in turns over the policies: a shared
        # machine's stalls land in single p99s, and a slow spell of minutes in one measurement of several
        # policies, not in every measurement of one.
        runs: dict[str, list[dict]] = {name: [] for name in policies}
        rows = {}
        for turn in range(repeats):
            for name, policy in policies.items():
                runs[name].append(latency(policy, NavConfig(moving=name in moving), calls=calls))
                if turn == repeats - 1:
                    row = rows[name] = {key: statistics.median(run[key] for run in runs[name]) for key in runs[name][0]}
                    print(f"{name:24s} one robot p50 {row['one_robot_p50_ms']:.3f} ms, "
                          f"p99 {row['one_robot_p99_ms']:.3f} ms; "
                          f"{row['decisions_per_s_at_1024']:,.0f} decisions/s at B = 1024", flush=True)  # fmt: skip
    facts = machine()
    lines = [
        "# Inference latency (observation tensors → heading)",
        "",
        command_line(command, facts),
        "",
        f"One robot: {calls} calls (p50, p99). B = 1024: median of {max(calls // 10, 3)} calls (fewer, at least 3, "
        f"where they add up to {BATCH_BUDGET_S:g} s). Each figure is the "
        f"median over {1 if args.quick else args.repeats} such measurements, taken in turns over the policies. "
        "The paper claims under 0.07 s per inference.",
        "",
        "| policy | one robot p50 (ms) | one robot p99 (ms) | per robot at B = 1024 (µs) | decisions/s at B = 1024 |",
        "| --- | ---: | ---: | ---: | ---: |",
        *(
            f"| {k} | {v['one_robot_p50_ms']:.3f} | {v['one_robot_p99_ms']:.3f} | {v['per_robot_at_1024_us']:.2f} | "
            f"{v['decisions_per_s_at_1024']:,.0f} |"
            for k, v in rows.items()
        ),
        "",
    ]
    json_path, md_path = write_results("inference", {"command": command, "machine": facts, "rows": rows},
                                       "\n".join(lines), args.out)  # fmt: skip
    print(f"wrote {md_path} and {json_path}")


if __name__ == "__main__":
    main()
