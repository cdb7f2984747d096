"""DDPG updates/s through this pipeline next to a bare-torch DDPG update of the same
networks, in one run; and collection frames/s.

    python -m aenav.bench.ddpg_updates          # -> sota_runs/benchmarks/ddpg_updates.{md,json}
    python -m aenav.bench.ddpg_updates --quick

Pipeline = ``TensorDictReplayBuffer.sample()`` + ``DDPGAgent.update`` (TorchRL's
``DDPGLoss`` with delayed actor and critic, TD(0), two Adam groups, ``SoftUpdate``).
Bare torch = the same layer sizes as ``nn.Sequential``, the same loss arithmetic, the
same (fused) Adam and a ``torch._foreach_lerp_`` soft update, sampling by index from
plain tensors.
"""

from __future__ import annotations

import copy

import torch
from torch import nn
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer

from aenav.agents import AgentConfig, build_ddpg
from aenav.bench.common import bench_args, interleaved_rates, machine, median_rate, write_results
from aenav.encoders.checkpoint import AECheckpoint
from aenav.encoders.config import AEConfig
from aenav.encoders.training import build_model
from aenav.envs.factory import make_env
from aenav.task import NavConfig
from aenav.training.buffer import BUFFER_KEYS


def paper_env(batch: int):
    ae = AEConfig()
    return make_env(NavConfig(), ae, AECheckpoint(build_model(ae), ae.identity()), batch_size=batch, for_agent=True)


def pipeline(cfg: AgentConfig, compile: bool = False):
    env = paper_env(8)
    agent = build_ddpg(cfg, env)
    if compile:
        agent.compile()
    buffer = TensorDictReplayBuffer(storage=LazyTensorStorage(cfg.buffer_size), batch_size=cfg.batch_size)
    buffer.extend(env.rollout(1250, break_when_any_done=False).reshape(-1).select(*BUFFER_KEYS))
    return lambda: agent.update(buffer.sample())


def bare_torch(cfg: AgentConfig):
    obs, n = 14, cfg.buffer_size
    actor = nn.Sequential(nn.Linear(obs, 1024), nn.Tanh(), nn.Linear(1024, 256), nn.Tanh(), nn.Linear(256, 1))
    critic = nn.Sequential(nn.Linear(obs + 1, 256), nn.ReLU(), nn.Linear(256, 1))
    actor_t, critic_t = copy.deepcopy(actor), copy.deepcopy(critic)
    optimiser = torch.optim.Adam(
        [{"params": actor.parameters(), "lr": cfg.actor_lr}, {"params": critic.parameters(), "lr": cfg.critic_lr}],
        fused=True,  # as the pipeline's
    )
    data = {"s": torch.randn(n, obs), "a": torch.rand(n, 1), "r": torch.randn(n, 1), "s2": torch.randn(n, obs),
            "d": torch.zeros(n, 1, dtype=torch.bool)}  # fmt: skip
    online = [*actor.parameters(), *critic.parameters()]
    target = [*actor_t.parameters(), *critic_t.parameters()]

    def update() -> None:
        idx = torch.randint(0, n, (cfg.batch_size,))
        s, a, r, s2, d = (data[k][idx] for k in ("s", "a", "r", "s2", "d"))
        with torch.no_grad():
            a2 = torch.pi * torch.tanh(actor_t(s2))
            y = r + cfg.gamma * (~d) * critic_t(torch.cat([s2, a2], -1))
        value_loss = (critic(torch.cat([s, a], -1)) - y).pow(2).mean()
        critic.requires_grad_(False)
        actor_loss = -critic(torch.cat([s, torch.pi * torch.tanh(actor(s))], -1)).mean()
        critic.requires_grad_(True)
        (actor_loss + value_loss).backward()
        optimiser.step()
        optimiser.zero_grad(set_to_none=True)
        with torch.no_grad():
            torch._foreach_lerp_(target, online, cfg.tau)

    return update


def collection(calls: int, repeats: int) -> dict:
    env = paper_env(8)
    agent = build_ddpg(AgentConfig(), env)
    holder = {"td": env.reset()}

    def step() -> None:
        with torch.no_grad():
            _, holder["td"] = env.step_and_maybe_reset(agent.policy(holder["td"]))

    return median_rate(step, 8, calls, repeats)


def main(argv: list[str] | None = None) -> None:
    args, command = bench_args("aenav.bench.ddpg_updates", __doc__, argv)
    repeats, calls = (1, 10) if args.quick else (args.repeats, 200)
    cfg = AgentConfig()
    runs = {
        "pipeline": pipeline(cfg),
        "bare torch": bare_torch(cfg),
        "pipeline, train.compile=true": pipeline(cfg, compile=True),
    }
    rows = interleaved_rates(runs, 1, calls, repeats)
    for name, row in rows.items():
        print(f"{name:10s}: {row['median']:.1f} updates/s at batch {cfg.batch_size}", flush=True)
    frames = collection(calls, repeats)
    ratio = rows["pipeline"]["median"] / rows["bare torch"]["median"]
    ratio_compiled = rows["pipeline, train.compile=true"]["median"] / rows["bare torch"]["median"]
    print(f"pipeline / bare torch = {ratio:.2f} (compiled {ratio_compiled:.2f})")
    print(f"collection: {frames['median']:.0f} frames/s (8 envs, actor + noise)")
    facts = machine()
    lines = [
        "# DDPG updates/s: this pipeline vs bare torch",
        "",
        f"Command: `{command}` · {facts['cpu']} · {facts['cores']} cores · torch {facts['torch']} · "
        f"{facts['torch_threads']} torch threads · {facts['date']}",
        "",
        f"The paper's networks (actor 14 → 1024 → 256 → 1, critic 15 → 256 → 1), batch {cfg.batch_size}, "
        f"median of {repeats} timings of {calls} updates, the implementations timed in turns.",
        "",
        "| implementation | updates/s | range |",
        "| --- | ---: | --- |",
        *(f"| {k} | {v['median']:.1f} | {v['min']:.1f}–{v['max']:.1f} |" for k, v in rows.items()),
        "",
        f"Pipeline / bare torch: {ratio:.2f} eager, {ratio_compiled:.2f} with `train.compile=true` (the loss "
        "compiled; its one-off compile time is not counted). Collection (8 batched envs, actor + exploration noise, "
        f"`step_and_maybe_reset`): {frames['median']:.0f} frames/s.",
        "",
    ]
    payload = {"command": command, "machine": facts, "rows": rows, "ratio": ratio, "ratio_compiled": ratio_compiled,
               "collection": frames}  # fmt: skip
    json_path, md_path = write_results("ddpg_updates", payload, "\n".join(lines), args.out)
    print(f"wrote {md_path} and {json_path}")


if __name__ == "__main__":
    main()
