"""The replay buffer's share of a training checkpoint: float32, compact, and compact with each next
observation stored once (linked).

    python -m aenav.bench.checkpoint_size            # -> sota_runs/benchmarks/checkpoint_size.{md,json}
    python -m aenav.bench.checkpoint_size --quick    # a smoke run (a small buffer)

``experiment=local_td3`` as train.py composes it: its env (the local view with visit counts), its
200,000-frame buffer filled to capacity with random-heading frames, saved as ``train.py`` saves it
(``buffer.state_dict()``): with ``train.compact_buffer=false``, with ``train.link_next=false``, and
as by default.
"""

from __future__ import annotations

import io

import torch

from aenav.bench.common import bench_args, machine, write_results
from aenav.bench.update_workloads import td3_env, td3_run
from aenav.envs.factory import feature_layout
from aenav.training.buffer import BUFFER_KEYS, add_batch, make_buffer


def saved_bytes(buffer) -> int:
    out = io.BytesIO()
    torch.save(buffer.state_dict(), out)
    return out.tell()


def main(argv: list[str] | None = None) -> None:
    args, command = bench_args("aenav.bench.checkpoint_size", __doc__, argv)
    run = td3_run()
    size = 4096 if args.quick else run.agent.buffer_size
    # The collector's batches: 32 robots x 2 steps, as experiment=local_td3 collects them.
    robots, steps = run.train.num_envs, run.train.frames_per_batch // run.train.num_envs
    env = td3_env(run, robots)
    rollout = env.rollout(steps * -(-size // (robots * steps)), break_when_any_done=False).select(*BUFFER_KEYS)
    batches = rollout.split(steps, dim=1)  # consecutive, as the collector gives them
    compact = feature_layout(run.env, run.obs, run.ae)
    rows = {}
    for name, layout, linked in (("float32 (train.compact_buffer=false)", None, False),
                                 ("compact, next observations stored (train.link_next=false)", compact, False),
                                 ("compact, next observations linked (the default)", compact, True)):  # fmt: skip
        buffer = make_buffer(size, run.agent.batch_size, layout=layout, linked=linked)
        for batch in batches:
            add_batch(buffer, batch)
        rows[name] = {"bytes": saved_bytes(buffer), "frames": len(buffer)}
        print(f"{name}: {rows[name]['bytes'] / 1e6:.1f} MB for {len(buffer)} frames", flush=True)
    ratios = {name: rows["float32 (train.compact_buffer=false)"]["bytes"] / row["bytes"] for name, row in rows.items()}
    facts = machine()
    layout = feature_layout(run.env, run.obs, run.ae)
    lines = [
        "# Replay buffer in the training checkpoint: float32, compact, compact with linked next observations",
        "",
        f"Command: `{command}` · torch {facts['torch']} · {facts['date']}",
        "",
        f"`experiment=local_td3`: observation = {layout.floats} float features, {layout.cells} 0/1 cells, "
        f"{layout.counts} visit counts; the buffer filled to {size:,} frames.",
        "",
        "| storage | checkpoint's buffer (MB) | float32 / this |",
        "| --- | ---: | ---: |",
        *(f"| {k} | {v['bytes'] / 1e6:.1f} | {ratios[k]:.2f}× |" for k, v in rows.items()),
        "",
        f"Filled as `train.py` fills it: {len(batches)} collector batches of {robots} robots × {steps} steps. "
        "Each sampled batch is the same in all three (tested: `tests/training/test_buffer_and_agents.py`).",
        "",
    ]
    payload = {"command": command, "machine": facts, "rows": rows, "ratios": ratios, "layout": layout.__dict__}
    json_path, md_path = write_results("checkpoint_size", payload, "\n".join(lines), args.out)
    print(f"wrote {md_path} and {json_path}")


if __name__ == "__main__":
    main()
