"""The performance figures of ``sota_runs/README.md``, in one run on one machine:

1. env robot-steps/s: the batched ``NavEnv`` (B = 4096) against the Gymnasium env in a loop;
2. DDPG updates/s: this pipeline against a bare-torch update of the same networks;
3. time to a given success: this pipeline's DDPG against Stable-Baselines3's (``[bench]`` extra).

    python -m aenav.bench.side_by_side                     # -> sota_runs/performance/side_by_side.{md,json}
    python -m aenav.bench.side_by_side --quick --frames 1024 --out /tmp/side

Run it alone: the machine is shared, and the three parts are timed one after another.
"""

from __future__ import annotations

import argparse

from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from aenav.agents import AgentConfig
from aenav.artifacts import output_dir
from aenav.bench.common import bench_args, command_line, interleaved_rates, machine, write_results
from aenav.bench.env_workloads import bench_env_rollout, bench_env_step, bench_gym
from aenav.bench.sb3_ddpg import first_reaching, train_pipeline, train_sb3
from aenav.bench.update_workloads import bare_torch, paper_env, paper_layout, pipeline
from aenav.config import CONF_DIR, TrainConfig, register_configs

OUT_DIR = output_dir("performance")


def _flags(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--frames", type=int, default=20_000, help="training frames per learner (default 20000)")
    parser.add_argument("--eval-every", type=int, default=2_000, help="frames between evaluations")
    parser.add_argument("--success", type=float, default=0.05, help="the success rate to time (default 0.05)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-sb3", action="store_true", help="skip part 3 (stable-baselines3 not installed)")
    parser.add_argument("overrides", nargs="*", default=["env=grid40", "agent=ddpg_ae"],
                        help="train.py overrides of the learners' run (default: env=grid40 agent=ddpg_ae)")  # fmt: skip


def training_run(args: argparse.Namespace) -> TrainConfig:
    register_configs()
    fixed = [f"train.total_frames={args.frames}", f"train.eval_every={args.eval_every}", "train.eval_episodes=200",
             f"train.threads={args.threads}", f"train.checkpoint_every={10 * args.frames}", "logger=none",
             "progress=false", f"seed={args.seed}"]  # fmt: skip
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return OmegaConf.to_object(compose(config_name="train", overrides=[*args.overrides, *fixed]))


def env_rows(repeats: int, quick: bool) -> list[dict]:
    rows = []
    for moving in (False, True):
        kind = "moving" if moving else "static"
        for name, fn in (("NavEnv.step", bench_env_step),
                         ("NavEnv rollout", bench_env_rollout)):  # fmt: skip
            rows.append({"maps": kind, "impl": f"{name}, B = 4096", **fn(moving, 4096, 4 if quick else 40, repeats)})
        rows.append({"maps": kind, "impl": "Gymnasium loop, B = 1",
                     **bench_gym(moving, 200 if quick else 2000, repeats)})  # fmt: skip
    return rows


def learner_row(name: str, evaluations: list[dict], success: float) -> dict:
    reached, last = first_reaching(evaluations, success), evaluations[-1]
    return {"learner": name, "reached": reached, "final": last, "best_success": max(e["success"] for e in evaluations),
            "frames_per_s": last["frames"] / last["seconds"], "evaluations": evaluations}  # fmt: skip


def markdown(payload: dict) -> str:
    facts, run = payload["machine"], payload["run"]
    lines = [
        "# Performance side by side", "",
        command_line(payload['command'], facts), "",
        "## Env robot-steps/s", "", "| maps | implementation | robot-steps/s (median) | range |",
        "| --- | --- | ---: | --- |",
    ]  # fmt: skip
    for r in payload["env"]:
        lines.append(f"| {r['maps']} | {r['impl']} | {r['median']:,.0f} | {r['min']:,.0f}–{r['max']:,.0f} |")
    lines += ["", "## DDPG updates/s (the paper's networks, batch 128)", "",
              "| implementation | updates/s (median) | range |", "| --- | ---: | --- |"]  # fmt: skip
    for name, r in payload["updates"].items():
        lines.append(f"| {name} | {r['median']:.1f} | {r['min']:.1f}–{r['max']:.1f} |")
    if payload["learners"]:
        lines += ["", f"## Time to {payload['success']:.0%} success ({run})", "",
                  "| learner | frames/s incl. updates and evaluations | reached at (s) | reached at (frames) | "
                  "best success | final success |", "| --- | ---: | ---: | ---: | ---: | ---: |"]  # fmt: skip
        for r in payload["learners"]:
            reached = r["reached"]
            at = ("not reached", "–") if reached is None else (f"{reached['seconds']:.0f}", f"{reached['frames']:,}")
            lines.append(f"| {r['learner']} | {r['frames_per_s']:.0f} | {at[0]} | {at[1]} | "
                         f"{r['best_success']:.1%} | {r['final']['success']:.1%} |")  # fmt: skip
    return "\n".join([*lines, ""])


def main(argv: list[str] | None = None) -> None:
    args, command = bench_args("aenav.bench.side_by_side", __doc__, argv, extra=_flags)
    for flag, value in (("--frames", args.frames), ("--eval-every", args.eval_every)):
        if value < 1:
            raise SystemExit(f"{flag} must be ≥ 1, got {value}")
    if not 0 < args.success <= 1:
        raise SystemExit(f"--success must be in (0, 1], got {args.success}")
    repeats = 1 if args.quick else args.repeats
    env = env_rows(repeats, args.quick)
    cfg = AgentConfig()
    runs = {"pipeline": pipeline(cfg, paper_env(8), paper_layout(), compile=True), "bare torch": bare_torch(cfg)}
    updates = interleaved_rates(runs, 1, 10 if args.quick else 200, repeats)
    learners = []
    if not args.no_sb3:
        run = training_run(args)
        learners = [learner_row("aenav (TorchRL)", train_pipeline(run), args.success),
                    learner_row("Stable-Baselines3 DDPG", train_sb3(run), args.success)]  # fmt: skip
    payload = {
        "command": command, "machine": machine(), "env": env, "updates": updates, "success": args.success,
        "run": " ".join(args.overrides) + f", {args.frames:,} frames, seed {args.seed}", "learners": learners,
    }  # fmt: skip
    json_path, md_path = write_results("side_by_side", payload, markdown(payload), args.out or OUT_DIR)
    print(markdown(payload))
    print(f"wrote {md_path} and {json_path}")


if __name__ == "__main__":
    main()
