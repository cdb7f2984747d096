"""Gradient updates/s through this pipeline next to a bare-torch update of the same networks, in
one run, for the paper's DDPG and for TD3 (``experiment=local_td3``); and collection frames/s.

    python -m aenav.bench.ddpg_updates          # -> sota_runs/benchmarks/ddpg_updates.{md,json}
    python -m aenav.bench.ddpg_updates --quick

Pipeline = ``TensorDictReplayBuffer.sample()`` + the agent's ``update`` (TorchRL's ``DDPGLoss`` /
``TD3Loss`` with delayed targets, TD(0), two Adam groups, the soft update), as ``train.py`` runs it
by default (``train.compile=true``, a compact buffer) and eager (``train.compile=false``). Bare
torch = the same layer sizes as ``nn.Sequential``, the same loss arithmetic, the same (fused)
Adam and a ``torch._foreach_lerp_`` soft update, sampling by index from plain float tensors.
"""

from __future__ import annotations

from aenav.agents import AgentConfig
from aenav.bench.common import bench_args, command_line, interleaved_rates, machine, paired_ratio, write_results
from aenav.bench.update_workloads import (
    bare_torch,
    bare_torch_td3,
    collection,
    paper_env,
    paper_layout,
    pipeline,
    td3_env,
    td3_run,
)  # fmt: skip
from aenav.envs.factory import feature_layout

VARIANTS = (" (default, train.compile=true)", ", train.compile=false")


def main(argv: list[str] | None = None) -> None:
    args, command = bench_args("aenav.bench.ddpg_updates", __doc__, argv)
    repeats, calls = (1, 10) if args.quick else (args.repeats, 200)
    ddpg, run = AgentConfig(), td3_run()
    env, local = paper_env(8), td3_env(run, 32)
    td3_layout = feature_layout(run.env, run.obs, run.ae)  # the replay buffers are compact, as train.py's
    obs, act = local.observation_spec["observation"].shape[-1], local.full_action_spec_unbatched["action"].shape[-1]
    runs = {
        "DDPG: pipeline (default, train.compile=true)": pipeline(ddpg, env, paper_layout(), compile=True),
        "DDPG: pipeline, train.compile=false": pipeline(ddpg, env, paper_layout()),
        "DDPG: bare torch": bare_torch(ddpg),
        "TD3: pipeline (default, train.compile=true)": pipeline(run.agent, local, td3_layout, compile=True),
        "TD3: pipeline, train.compile=false": pipeline(run.agent, local, td3_layout),
        "TD3: bare torch": bare_torch_td3(run.agent, obs, act),
    }
    rows = interleaved_rates(runs, 1, calls, repeats, warmup=2 * run.agent.policy_delay)
    for name, row in rows.items():
        print(f"{name:36s}: {row['median']:.1f} updates/s", flush=True)
    ratios = {f"{algo}{variant}": paired_ratio(rows[f"{algo}: pipeline{variant}"], rows[f"{algo}: bare torch"])
              for algo in ("DDPG", "TD3") for variant in VARIANTS}  # fmt: skip
    frames = collection(calls, repeats)
    for name, ratio in ratios.items():
        print(f"{name}: pipeline / bare torch = {ratio:.2f}")
    print(f"collection: {frames['median']:.0f} frames/s (8 envs, actor + noise)")
    facts = machine()
    td3 = run.agent
    lines = [
        "# Gradient updates/s: this pipeline vs bare torch",
        "",
        command_line(command, facts),
        "",
        f"DDPG: the paper's networks (actor 14 → 1024 → 256 → 1, critic 15 → 256 → 1), batch {ddpg.batch_size}. "
        f"TD3: `experiment=local_td3` (observation {obs}, actor {td3.actor_hidden}, twin critics {td3.critic_hidden}, "
        f"action {act}, policy delay {td3.policy_delay}), batch {td3.batch_size}. Median of {repeats} timings of "
        f"{calls} updates, the implementations timed in turns; pipeline / bare torch is the median over the "
        f"{repeats} rounds of the two rates' ratio within a round; compile time is not counted.",
        "",
        "| implementation | updates/s | range | pipeline / bare torch |",
        "| --- | ---: | --- | ---: |",
    ]
    for name, v in rows.items():
        algo, _, variant = name.partition(": ")
        ratio = ratios.get(algo + variant.removeprefix("pipeline")) if variant.startswith("pipeline") else None
        lines.append(f"| {name} | {v['median']:.1f} | {v['min']:.1f}–{v['max']:.1f} | "
                     f"{'' if ratio is None else f'{ratio:.2f}'} |")  # fmt: skip
    lines += ["", f"Collection (8 batched envs, the paper's actor + exploration noise, `step_and_maybe_reset`): "
              f"{frames['median']:.0f} frames/s.", ""]  # fmt: skip
    payload = {"command": command, "machine": facts, "rows": rows, "ratios": ratios, "collection": frames}
    json_path, md_path = write_results("ddpg_updates", payload, "\n".join(lines), args.out)
    print(f"wrote {md_path} and {json_path}")


if __name__ == "__main__":
    main()
