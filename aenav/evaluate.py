"""Evaluate policies on named suites: ``python -m aenav.evaluate --policy astar,PATH``.

    python -m aenav.evaluate --episodes 1000        # every classical planner, bare and shielded, and the oracle
    python -m aenav.evaluate --policy oracle,predictive,shield:predictive,shield:astar,astar --suites speeds
    python -m aenav.evaluate --policy outputs/train/<run>/agent.pt --suites static,moving --out eval/

``--policy`` takes planner names (straight, astar, apf, predictive; oracle, which is privileged:
handed the true obstacle state, an upper bound, marked so in every table) and ``agent.pt`` files
(or run dirs) of trained policies, comma-separated, each optionally named as ``LABEL=SPEC``;
``shield:SPEC`` puts the safety filter of ``aenav.shield`` around a policy (``shield1:SPEC``: without
its lookahead). The default compares like with like: each classical planner bare and behind the
same shield.
Suites: ``static`` (the paper's maps), ``moving`` (v_max 0.25, 0.5, 1.0 m/s), ``speeds`` (v_max 0, 0.25, 0.5, 0.75, 1.0
m/s: the dynamic-environment sweep of ``sota_runs/``), ``movingai`` (the four MovingAI maps of
``aenav/evaluation/maps``, copied from the project's shared maps, padded). Every
policy meets the same episodes. Writes ``eval.json`` and ``eval.md`` to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import torch
from tqdm.auto import tqdm

from aenav.evaluation.metrics import episode_metrics, latency
from aenav.evaluation.rollout import is_privileged, rollout
from aenav.evaluation.suites import make_suites
from aenav.planners import BASELINES
from aenav.task import NavConfig

DEFAULT_POLICIES = "straight,astar,apf,predictive,shield:straight,shield:astar,shield:apf,shield:predictive,oracle"
"""Every classical planner bare and behind the same shield, and the privileged upper bound."""
COLUMNS = ("success", "collision", "out_of_map", "truncated", "unreachable", "path_ratio_median", "steps_mean")


SHIELD = "shield:"
SHIELD_ONE_STEP = "shield1:"  # the shield without its lookahead (an ablation)


def load_policy(spec: str):
    """``(name, policy)`` for a baseline name or an ``agent.pt`` / run dir (named after its
    folder); ``shield:SPEC`` wraps it in :class:`~aenav.shield.SafetyShield` (named
    ``<name>+shield``; ``shield1:SPEC``, ``<name>+shield1``, without the lookahead);
    ``LABEL=SPEC`` names it."""
    label, sep, rest = spec.partition("=")
    if sep:
        if not label or not rest:
            raise ValueError(f"a named policy is LABEL=SPEC, got {spec!r}")
        return label, load_policy(rest)[1]
    for prefix, lookahead in ((SHIELD, True), (SHIELD_ONE_STEP, False)):
        if spec.startswith(prefix):
            from aenav.shield import SafetyShield

            name, policy = load_policy(spec[len(prefix) :])
            return f"{name}+{prefix[:-1]}", SafetyShield(policy, lookahead=lookahead)
    if spec in BASELINES:
        return spec, BASELINES[spec]()
    from aenav.policy import Policy

    policy = Policy.load(spec)
    return policy.path.parent.name, policy


def evaluate(policies: list[str], suites: list[str], episodes: int, *, maps_dir=None, device="cpu",
             progress: bool = True) -> dict:  # fmt: skip
    results: dict = {"episodes": episodes, "suites": {}, "latency": {}, "privileged": []}
    loaded = [load_policy(spec) for spec in policies]
    results["privileged"] = [name for name, policy in loaded if is_privileged(policy)]
    grid_size = next((p.grid_size for _, p in loaded if hasattr(p, "grid_size")), 40)
    bar = tqdm(total=len(loaded) * len(make_suites(suites, grid_size=grid_size, maps_dir=maps_dir)),
               desc="evaluate", disable=not progress)  # fmt: skip
    for name, policy in loaded:
        # The suites are rebuilt for every policy, so that each meets exactly the same episodes.
        for suite in make_suites(suites, grid_size=grid_size, maps_dir=maps_dir, device=device):
            done = rollout(suite.task, policy, episodes, record_obstacles=False)
            results["suites"].setdefault(suite.name, {})[name] = episode_metrics(done, suite.task.config)
            bar.update()
        results["latency"][name] = latency(policy, NavConfig(grid_size=grid_size), device=device)
    bar.close()
    return results


RATES = COLUMNS[:4]


def markdown(results: dict, command: str) -> str:
    lines = [f"# Evaluation ({results['episodes']} episodes per suite)", "", f"Command: `{command}`", ""]
    privileged = set(results.get("privileged", []))
    if privileged:
        lines += ["*(privileged)*: handed the true obstacle state, not a policy to deploy: an upper bound.", ""]

    def shown(policy: str) -> str:
        return f"{policy} *(privileged)*" if policy in privileged else policy

    lines += ["| suite | policy | " + " | ".join(COLUMNS) + " |", "| --- | --- |" + " ---: |" * len(COLUMNS)]
    for suite, by_policy in results["suites"].items():
        for policy, m in by_policy.items():
            ratio = "–" if m["path_ratio_median"] is None else f"{m['path_ratio_median']:.3f}"
            values = [f"{m[c]:.1%}" for c in RATES] + [str(m["unreachable"]), ratio, f"{m['steps_mean']:.1f}"]
            lines.append(f"| {suite} | {shown(policy)} | " + " | ".join(values) + " |")
    lines += ["", "| policy | one robot p50 (ms) | one robot p99 (ms) | per robot at B = 1024 (µs) |",
              "| --- | ---: | ---: | ---: |"]  # fmt: skip
    for policy, lat in results["latency"].items():
        lines.append(f"| {shown(policy)} | {lat['one_robot_p50_ms']:.3f} | {lat['one_robot_p99_ms']:.3f} | "
                     f"{lat['per_robot_at_1024_us']:.2f} |")  # fmt: skip
    return "\n".join([*lines, ""])


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--policy", default=DEFAULT_POLICIES, help="comma-separated planners and/or agent.pt")
    parser.add_argument("--suites", default="static,moving,movingai",
                        help="comma-separated: static, moving, speeds, movingai")  # fmt: skip
    parser.add_argument("--episodes", type=int, default=1000)
    parser.add_argument("--out", default="outputs/eval")
    parser.add_argument("--maps-dir", default=None, help="folder of MovingAI .map files (default: the four shipped)")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--device", default="cpu")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.episodes < 1:
        raise SystemExit(f"--episodes must be ≥ 1, got {args.episodes}")
    torch.set_num_threads(args.threads)
    command = " ".join(["python -m aenav.evaluate", *(sys.argv[1:] if argv is None else argv)])
    results = evaluate(args.policy.split(","), args.suites.split(","), args.episodes, maps_dir=args.maps_dir,
                       device=args.device)  # fmt: skip
    results["command"] = command
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "eval.json").write_text(json.dumps(results, indent=2) + "\n")
    text = markdown(results, command)
    (out / "eval.md").write_text(text)
    print(text)
    print(f"wrote {out / 'eval.json'} and {out / 'eval.md'}")


if __name__ == "__main__":
    main()
