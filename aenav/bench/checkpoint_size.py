"""The replay buffer's share of a training checkpoint, float32 against compact storage.

    python -m aenav.bench.checkpoint_size            # -> sota_runs/benchmarks/checkpoint_size.{md,json}
    python -m aenav.bench.checkpoint_size --quick    # a smoke run (a small buffer)

``experiment=local_td3`` as train.py composes it: its env (the local view with visit counts), its
200,000-frame buffer filled to capacity with random-heading frames, saved as ``train.py`` saves it
(``buffer.state_dict()``), once with ``train.compact_buffer=false`` and once with the default.
"""

from __future__ import annotations

import io

import torch

from aenav.bench.common import bench_args, machine, write_results
from aenav.bench.update_workloads import td3_env, td3_run
from aenav.envs.factory import feature_layout
from aenav.training.buffer import BUFFER_KEYS, make_buffer


def saved_bytes(buffer) -> int:
    out = io.BytesIO()
    torch.save(buffer.state_dict(), out)
    return out.tell()


def main(argv: list[str] | None = None) -> None:
    args, command = bench_args("aenav.bench.checkpoint_size", __doc__, argv)
    run = td3_run()
    size = 4096 if args.quick else run.agent.buffer_size
    env = td3_env(run, 1024)
    frames = env.rollout(-(-size // 1024), break_when_any_done=False).reshape(-1)[:size].select(*BUFFER_KEYS)
    rows = {}
    for name, layout in (("float32 (train.compact_buffer=false)", None),
                         ("compact (the default)", feature_layout(run.env, run.obs, run.ae))):  # fmt: skip
        buffer = make_buffer(size, run.agent.batch_size, layout=layout)
        buffer.extend(frames)
        rows[name] = {"bytes": saved_bytes(buffer), "frames": len(buffer)}
        print(f"{name}: {rows[name]['bytes'] / 1e6:.1f} MB for {len(buffer)} frames", flush=True)
    ratio = rows["float32 (train.compact_buffer=false)"]["bytes"] / rows["compact (the default)"]["bytes"]
    facts = machine()
    layout = feature_layout(run.env, run.obs, run.ae)
    lines = [
        "# Replay buffer in the training checkpoint: float32 vs compact",
        "",
        f"Command: `{command}` · torch {facts['torch']} · {facts['date']}",
        "",
        f"`experiment=local_td3`: observation = {layout.floats} float features, {layout.cells} 0/1 cells, "
        f"{layout.counts} visit counts; the buffer filled to {size:,} frames (observation and next observation each).",
        "",
        "| storage | checkpoint's buffer (MB) |",
        "| --- | ---: |",
        *(f"| {k} | {v['bytes'] / 1e6:.1f} |" for k, v in rows.items()),
        "",
        f"Float32 / compact: {ratio:.2f}×. Each sampled batch is the same either way (tested: "
        "`tests/training/test_buffer_and_agents.py`).",
        "",
    ]
    payload = {"command": command, "machine": facts, "rows": rows, "ratio": ratio, "layout": layout.__dict__}
    json_path, md_path = write_results("checkpoint_size", payload, "\n".join(lines), args.out)
    print(f"wrote {md_path} and {json_path}")


if __name__ == "__main__":
    main()
