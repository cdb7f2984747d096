"""Does ``train.compile=true`` change Table 1's updates, and is it faster? (issue 16, step 1)

    python sota_runs/table1/compile_check.py [--frames 3000] [--speed-frames 20000] [--out DIR]

Runs ``train.py experiment=table1 obs=raw env=grid10 seed=0`` eagerly and compiled, one process
at a time, at one thread (torch, OpenMP and Inductor's compile workers), in DIR (default /tmp/aenav_compile):
1. equivalence: ``--frames`` frames each; compares every tensor of the final training checkpoint (actor,
   critic, both targets, Adam moments) and every logged evaluation / loss;
2. speed: ``--speed-frames`` frames each, eval every 10k as in the paper-budget runs; reads
   frames/s, updates/s and wall seconds from metrics.json.
Writes the findings to sota_runs/table1/paper_budget/compile_check.md.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import platform
import shlex
import subprocess
import sys
import time
from pathlib import Path

import torch

ROOT = Path(__file__).resolve().parents[2]
REPORT = ROOT / "sota_runs" / "table1" / "paper_budget" / "compile_check.md"
BASE = ["experiment=table1", "obs=raw", "env=grid10", "seed=0", "logger=csv", "progress=false"]
ENV = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "TORCHINDUCTOR_COMPILE_THREADS": "1"}


REUSE = False


def run(run_dir: Path, compile_: bool, frames: int, extra: list[str]) -> tuple[list[str], float]:
    args = [*BASE, f"train.total_frames={frames}", f"train.compile={str(compile_).lower()}", *extra,
            f"hydra.run.dir={run_dir}"]  # fmt: skip
    cmd = [sys.executable, "train.py", *args]
    if REUSE and (run_dir / "metrics.json").is_file():
        print("reusing", run_dir, flush=True)
        return cmd, float("nan")
    print("$", " ".join(shlex.quote(a) for a in cmd), flush=True)
    tick = time.perf_counter()
    subprocess.run(cmd, cwd=ROOT, env={**os.environ, **ENV}, check=True)
    return cmd, time.perf_counter() - tick


def flatten(obj, prefix=""):
    """Every tensor of a nested state dict, by dotted key."""
    if isinstance(obj, torch.Tensor):
        yield prefix, obj
    elif isinstance(obj, dict):
        for k, v in obj.items():
            yield from flatten(v, f"{prefix}.{k}" if prefix else str(k))
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            yield from flatten(v, f"{prefix}.{i}")


def state_diff(a: Path, b: Path, part: str) -> tuple[float, float, int, int]:
    """(max abs diff, max |value|, tensors, tensors equal bit for bit) over the checkpoints' ``part``."""
    sa = dict(flatten(torch.load(a, weights_only=False)[part]))
    sb = dict(flatten(torch.load(b, weights_only=False)[part]))
    assert sa.keys() == sb.keys(), (part, sa.keys() ^ sb.keys())
    diff = scale = 0.0
    equal = 0
    for key, x in sa.items():
        y = sb[key]
        if not x.is_floating_point():
            assert torch.equal(x, y), key
            equal += 1
            continue
        diff = max(diff, (x.double() - y.double()).abs().max().item() if x.numel() else 0.0)
        scale = max(scale, x.double().abs().max().item() if x.numel() else 0.0)
        equal += int(torch.equal(x, y))
    return diff, scale, len(sa), equal


def scalars(run_dir: Path) -> dict[str, list[tuple[int, float]]]:
    """Every logged scalar series of the run's csv logger (name -> [(step, value)])."""
    out = {}
    for path in sorted((run_dir / "csv").rglob("*.csv")):
        name = path.relative_to(run_dir / "csv").with_suffix("").as_posix().split("/", 2)[-1]
        with path.open() as f:
            out[name] = [(int(float(r[0])), float(r[1])) for r in csv.reader(f) if r and r[0][0].isdigit()]
    return out


def series_diff(a: Path, b: Path) -> dict[str, tuple[float, int | None, int, int]]:
    """Per series: (max abs diff over the steps both runs logged, the first step where the two differ by
    more than 1e-5 relative, steps logged by both, steps logged by only one)."""
    sa, sb = scalars(a), scalars(b)
    out = {}
    for name in sorted(sa.keys() & sb.keys()):
        if name.startswith("time/"):
            continue
        xa, xb = dict(sa[name]), dict(sb[name])
        common = sorted(xa.keys() & xb.keys())
        gaps = [abs(xa[s] - xb[s]) for s in common]
        apart = [s for s, g in zip(common, gaps, strict=False) if g > 1e-5 * max(abs(xa[s]), 1.0)]
        out[name] = (max(gaps, default=0.0), apart[0] if apart else None, len(common), len(xa.keys() ^ xb.keys()))
    return out


def per_update(steps: int, seed: int = 0, rounds: int = 0, block: int = 0):
    """Two copies of the same agent (``experiment=table1 obs=raw env=grid10``), one eager, one
    compiled, fed the same batches: (update, max abs loss diff, max abs parameter diff, max |param|)."""
    import copy

    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from aenav.agents import build_agent
    from aenav.config import CONF_DIR, TrainConfig, register_configs
    from aenav.envs.factory import make_env

    register_configs()
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose("train", overrides=BASE[:4])
    run: TrainConfig = OmegaConf.to_object(cfg)
    torch.set_num_threads(1)
    torch.manual_seed(seed)
    env = make_env(run.env, run.obs, None, batch_size=run.train.num_envs, seed=seed, for_agent=True)
    eager = build_agent(run.agent, env)
    compiled = build_agent(run.agent, env)
    compiled.loss.load_state_dict(copy.deepcopy(eager.loss.state_dict()))
    compiled.compile()
    with torch.no_grad():
        data = env.rollout(64, eager.policy, break_when_any_done=False).reshape(-1)  # 512 frames of experience
    out = []
    for step in range(1, steps + 1):
        batch = data[torch.randint(0, data.numel(), (run.agent.batch_size,))]
        la, lb = eager.update(batch.clone()), compiled.update(batch.clone())
        loss = max((la[k] - lb[k]).abs().max().item() for k in ("loss_value", "loss_actor"))
        sa, sb = eager.loss.state_dict(), compiled.loss.state_dict()
        par = max((sa[k].double() - sb[k].double()).abs().max().item() for k in sa if sa[k].is_floating_point())
        scale = max(sa[k].abs().max().item() for k in sa if sa[k].is_floating_point())
        out.append((step, loss, par, scale))
    # Interleaved timing: blocks of `block` updates, eager then compiled, `rounds` times, so that the load
    # of other processes on the shared CPU falls on both alike.
    seconds = {"eager": [], "compiled": []}
    for _ in range(rounds):
        batches = [data[torch.randint(0, data.numel(), (run.agent.batch_size,))] for _ in range(block)]
        for name, agent in (("eager", eager), ("compiled", compiled)):
            tick = time.perf_counter()
            for batch in batches:
                agent.update(batch)
            seconds[name].append(time.perf_counter() - tick)
    return out, seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--frames", type=int, default=3000)
    parser.add_argument("--speed-frames", type=int, default=20000)
    parser.add_argument("--out", type=Path, default=Path("/tmp/aenav_compile"))
    parser.add_argument("--updates", type=int, default=300, help="steps of the same-batch per-update check")
    parser.add_argument("--rounds", type=int, default=20, help="interleaved timing: rounds of --block updates")
    parser.add_argument("--block", type=int, default=200)
    parser.add_argument("--reuse", action="store_true", help="keep the runs already complete in --out")
    opts = parser.parse_args()
    global REUSE
    REUSE = opts.reuse
    lines = ["# Does `train.compile=true` change Table 1's DDPG updates? Is it faster?", "",
             "Generated by", "", "```", "python " + " ".join(shlex.quote(a) for a in sys.argv), "```", "",
             f"on {platform.processor() or platform.machine()}, {os.cpu_count()} cores (shared with other work), "
             f"torch {torch.__version__}; every run alone, one thread "
             f"({', '.join(f'{k}={v}' for k, v in ENV.items())}, table1's `train.threads: 1`).", ""]  # fmt: skip
    if opts.reuse:
        lines += [
            "`--reuse`: the runs already complete in `--out` were kept from an earlier invocation with the same "
            "settings (their commands are listed below); sections 1b and 2b were measured anew.",
            "",
        ]

    # 1. Equivalence on a short seeded run.
    dirs = {m: opts.out / f"equiv_{m}" for m in ("eager", "compiled", "eager_again")}
    cmds = {m: run(d, m == "compiled", opts.frames, ["train.checkpoint_every=1000000"])[0] for m, d in dirs.items()}
    control = state_diff(dirs["eager"] / "checkpoint.pt", dirs["eager_again"] / "checkpoint.pt", "loss")
    lines += [f"## 1. Equivalence: {opts.frames} frames, seed 0", "", "```"]
    lines += [" ".join(shlex.quote(a) for a in c[1:]) for c in cmds.values()]
    lines += [
        "```",
        "",
        "Final training checkpoint (`checkpoint.pt`, written at the last frame):",
        "",
        "| part | tensors | bit-for-bit equal | max abs diff | max abs value |",
        "|---|---|---|---|---|",
    ]
    diffs = {}
    for part in ("loss", "optimiser"):
        d, s, n, eq = state_diff(dirs["eager"] / "checkpoint.pt", dirs["compiled"] / "checkpoint.pt", part)
        diffs[part] = d
        what = "actor, critic, target actor, target critic" if part == "loss" else "Adam moments and steps"
        lines.append(f"| `{part}` ({what}) | {n} | {eq} | {d:.3g} | {s:.3g} |")
    ma = json.loads((dirs["eager"] / "metrics.json").read_text())
    mb = json.loads((dirs["compiled"] / "metrics.json").read_text())
    lines += ["", f"Control, the eager run repeated (`equiv_eager_again`): max abs parameter diff {control[0]:.3g}, "
              f"{control[3]} of {control[2]} tensors bit-for-bit equal (the eager run is deterministic).", "",
              f"Updates: {ma['updates']} eager, {mb['updates']} compiled.", "",
              "Logged series, eager vs compiled (train/* are logged at the batches where an episode ended, which "
              "differ once the runs drift apart):", "",
              "| series | max abs diff | first step apart (> 1e-5 relative) | steps in both | steps in one only |",
              "|---|---|---|---|---|"]  # fmt: skip
    series = series_diff(dirs["eager"], dirs["compiled"])
    lines += [
        f"| `{k}` | {v[0]:.3g} | {v[1] if v[1] is not None else '–'} | {v[2]} | {v[3]} |" for k, v in series.items()
    ]
    starts = [v[1] for v in series.values() if v[1] is not None]
    repeat = series_diff(dirs["eager"], dirs["eager_again"])
    lines += [
        "",
        "The eager run repeated: max abs diff of every logged series "
        f"{max((v[0] for v in repeat.values()), default=0):.3g}, steps in one only "
        f"{sum(v[3] for v in repeat.values())}.",
    ]
    ev = [(e["frames"], e["success"], f["success"], e["return"], f["return"])
          for e, f in zip(ma["evaluations"], mb["evaluations"], strict=False)]  # fmt: skip
    lines += [
        "",
        "| eval at frames | success eager | success compiled | return eager | return compiled |",
        "|---|---|---|---|---|",
    ] + [f"| {a} | {b:.3f} | {c:.3f} | {d:.4f} | {e:.4f} |" for a, b, c, d, e in ev]

    # 1b. Same batches, one update at a time: is a gap float reordering, amplified, or a real difference?
    steps, timing = per_update(opts.updates, rounds=opts.rounds, block=opts.block)
    shown = [r for r in steps if r[0] in (1, 2, 3, 5, 10, 20, 50, 100, 200, 300, 500, 1000) or r[0] == len(steps)]
    lines += [
        "",
        f"## 1b. Same state, same batches, {opts.updates} updates in one process",
        "",
        "Two copies of the agent (same initial weights; one `torch.compile`d as `train.compile=true` does) "
        "are fed identical replay batches (512 frames of exploratory experience, resampled per update):",
        "",
        "| update | max abs diff of losses | max abs diff of parameters (online + target) | max abs parameter |",
        "|---|---|---|---|",
    ] + [f"| {a} | {b:.3g} | {c:.3g} | {d:.3g} |" for a, b, c, d in shown]
    first = steps[0][2]

    # 2. Speed over a longer piece, one run at a time.
    speed = {}
    for m in ("eager", "compiled"):
        d = opts.out / f"speed_{m}"
        cmd, wall = run(
            d, m == "compiled", opts.speed_frames, ["train.eval_every=10000", "train.checkpoint_every=1000000"]
        )
        s = json.loads((d / "metrics.json").read_text())
        speed[m] = {"cmd": cmd, "wall": wall, **{k: s[k] for k in ("frames", "updates", "seconds", "fps",
                                                                    "updates_per_s")}}  # fmt: skip
    lines += ["", f"## 2. Speed: {opts.speed_frames} frames each, eval every 10,000 frames", "", "```"]
    lines += [" ".join(shlex.quote(a) for a in v["cmd"][1:]) for v in speed.values()]
    lines += [
        "```",
        "",
        "| mode | frames | updates | run seconds (metrics.json) | "
        "frames/s overall | updates/s (update time only) | collect frames/s |",
        "|---|---|---|---|---|---|---|",
    ]
    for m, v in speed.items():
        lines.append(
            f"| {m} | {v['frames']} | {v['updates']} | {v['seconds']:.1f} | "
            f"{v['frames'] / v['seconds']:.1f} | {v['updates_per_s']:.1f} | {v['fps']:.0f} |"
        )
    gain = speed["eager"]["seconds"] / speed["compiled"]["seconds"]
    bitwise = max(diffs.values()) == 0
    reordering = steps[0][2] < 1e-5
    rate = {m: [opts.block / t for t in ts] for m, ts in timing.items()}
    ratio = sorted(e / c for e, c in zip(timing["eager"], timing["compiled"], strict=False))
    med = ratio[len(ratio) // 2]
    lines += [
        "",
        f"## 2b. Updates alone, interleaved: {opts.rounds} rounds of {opts.block} updates eager, then the "
        "same batches compiled (section 1b's agents, after their warm-up), so that other load on the CPU "
        "falls on both alike",
        "",
        "| mode | updates/s median | min | max |",
        "|---|---|---|---|",
    ]
    for m, r in rate.items():
        r = sorted(r)
        lines.append(f"| {m} | {r[len(r) // 2]:.1f} | {r[0]:.1f} | {r[-1]:.1f} |")
    lines += ["", f"Per round, compiled speed / eager speed: median {med:.2f}, range {ratio[0]:.2f}–{ratio[-1]:.2f}."]
    lines += [
        "",
        "## Verdict",
        "",
        f"- bit-for-bit equal over the {opts.frames}-frame run: {'yes' if bitwise else 'no'} (final parameters "
        f"{diffs['loss']:.3g} apart, Adam state {diffs['optimiser']:.3g}); the logged series first drift "
        f"apart at frame {min(starts) if starts else '–'};",
        f"- one update from the same state and batch: parameters differ by {first:.3g} "
        f"(float reordering if ~1e-7..1e-6), after {len(steps)} same-batch updates by {steps[-1][2]:.3g};",
        f"- speed: compiled is {gain:.2f}x the eager run's speed over {opts.speed_frames} frames "
        "(run seconds incl. compile and evaluations; the two ran one after the other, under whatever else the "
        "shared CPU was running);",
        f"- updates alone, interleaved: compiled is {med:.2f}x eager (median of {opts.rounds} rounds);",
        "- use `train.compile=true` for the paper-budget runs: "
        + (
            "yes (equivalent per update up to float reordering, and faster both end to end and in the "
            "interleaved update timing)."
            if (bitwise or reordering) and gain > 1.05 and med > 1.05
            else "no (not both equivalent up to float reordering and faster end to end and interleaved)."
        ),
    ]
    REPORT.parent.mkdir(parents=True, exist_ok=True)
    REPORT.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
