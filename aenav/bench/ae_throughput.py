"""Autoencoder training throughput against the matmul roofline, and encoder transform throughput.

    python -m aenav.bench.ae_throughput            # -> sota_runs/benchmarks/ae_throughput.{md,json}
    python -m aenav.bench.ae_throughput --quick

Training rows time the project's own update (``aenav.encoders.training.make_update``:
forward, MSE, backward, NAdam) on minibatches drawn as training draws them. FLOPs per
sample are 6·Σ in·out over the Linear layers (2 forward, 4 backward). The roofline is
the same three matmuls per layer (forward, grad-input, grad-weight), same shapes, in
plain torch, timed in the same run.
"""

from __future__ import annotations

import json

import torch
from tensordict import TensorDict

from aenav.artifacts import output_dir
from aenav.bench.common import bench_args, command_line, machine, median_rate, write_results
from aenav.encoders.config import AEConfig
from aenav.encoders.training import build_model, make_update
from aenav.encoders.transforms import GridEncoder
from aenav.task import NavConfig
from aenav.task.obstacles import cells_to_grid, sample_obstacle_cells

PAPER_SAMPLES = 80_000 * 100  # 80k training maps × 100 epochs
FULL_RUN_REPORT = output_dir("autoencoder/paper/ae_quality.json")


def linear_shapes(model: torch.nn.Module) -> list[tuple[int, int]]:
    return [(m.in_features, m.out_features) for m in model.modules() if isinstance(m, torch.nn.Linear)]


def flop_per_sample(model: torch.nn.Module) -> int:
    return 6 * sum(a * b for a, b in linear_shapes(model))


def bench_training(cfg: AEConfig, batch: int, calls: int, repeats: int) -> dict:
    torch.manual_seed(0)
    model = build_model(cfg)
    update = make_update(model, torch.optim.NAdam(model.parameters(), lr=cfg.lr))
    data = torch.rand(20_000, model.input_dim) < 0.03
    order = torch.randperm(len(data))
    counter = [0]

    def run() -> None:
        start = (counter[0] * batch) % (len(data) - batch)
        counter[0] += 1
        update(data[order[start : start + batch]].float())

    result = median_rate(run, batch, calls, repeats)
    result["gflops"] = result["median"] * flop_per_sample(model) / 1e9
    return result


def bench_roofline(model: torch.nn.Module, batch: int, calls: int, repeats: int) -> dict:
    mats = []
    for a, b in linear_shapes(model):
        mats.append((torch.randn(batch, a), torch.randn(a, b), torch.randn(batch, b)))

    def run() -> None:
        for x, w, g in mats:
            torch.mm(x, w)  # forward
            torch.mm(g, w.t())  # grad of the input
            torch.mm(x.t(), g)  # grad of the weight

    result = median_rate(run, batch, calls, repeats)
    result["gflops"] = result["median"] * flop_per_sample(model) / 1e9
    return result


def bench_encoder(batch: int, calls: int, repeats: int) -> dict:
    nav = NavConfig()
    model = build_model(AEConfig())
    cells, active = sample_obstacle_cells(batch, nav.grid_size, nav.k_min, nav.k_max)
    td = TensorDict({"grid": cells_to_grid(cells, active, nav.grid_size)}, batch_size=[batch])
    encoder = GridEncoder(model.encoder, model.code_size)
    return median_rate(lambda: encoder._call(td), batch, calls, repeats)


def main(argv: list[str] | None = None) -> None:
    args, command = bench_args("aenav.bench.ae_throughput", __doc__, argv)
    repeats = 1 if args.quick else args.repeats
    cfg = AEConfig()
    model = build_model(cfg)
    rows = []
    for batch in (32, 128, 256):
        calls = 20 if args.quick else max(20_000 // batch, 50)
        train = bench_training(cfg, batch, calls, repeats)
        roof = bench_roofline(model, batch, calls, repeats)
        rows.append({"batch": batch, "train": train, "roofline": roof, "fraction": train["gflops"] / roof["gflops"]})
        print(
            f"batch {batch:4d}: {train['median']:>9,.0f} samples/s, {train['gflops']:.1f} GFLOP/s = "
            f"{rows[-1]['fraction']:.0%} of matmul {roof['gflops']:.1f} GFLOP/s; paper config "
            f"{PAPER_SAMPLES / train['median'] / 60:.1f} min",
            flush=True,
        )
    encoder = bench_encoder(4096, 5 if args.quick else 50, repeats)
    print(f"GridEncoder at B = 4096: {encoder['median']:,.0f} grids/s")
    full = json.loads(FULL_RUN_REPORT.read_text()) if FULL_RUN_REPORT.is_file() else None

    facts = machine()
    lines = [
        "# Autoencoder throughput",
        "",
        command_line(command, facts),
        "",
        f"The paper's autoencoder ({' → '.join(str(a) for a, _ in linear_shapes(model))} → {model.input_dim}), "
        f"{flop_per_sample(model) / 1e6:.2f} MFLOP per training sample. Training = the project's update "
        "(forward, MSE, backward, NAdam); matmul roofline = the same forward and backward matmuls in plain torch, "
        f"same run. Median of {repeats} timings. The default batch size is 32.",
        "",
        "| batch | training samples/s | training GFLOP/s | matmul GFLOP/s | fraction | 80k maps × 100 epochs |",
        "| ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for r in rows:
        minutes = PAPER_SAMPLES / r["train"]["median"] / 60
        lines.append(
            f"| {r['batch']} | {r['train']['median']:,.0f} | {r['train']['gflops']:.1f} | "
            f"{r['roofline']['gflops']:.1f} | {r['fraction']:.0%} | {minutes:.1f} min (projected) |"
        )
    lines += ["", f"`GridEncoder` (40×40 → 10, frozen, no grad) at B = 4096: {encoder['median']:,.0f} grids/s.", ""]
    if full is not None:
        lines += [
            f"Measured full run (`sota_runs/autoencoder/paper`, batch 32, 100 epochs, evaluation included): "
            f"{full['train_seconds'] / 60:.1f} min, {full['samples_per_s']:,.0f} samples/s.",
            "",
        ]
    payload = {"command": command, "machine": facts, "rows": rows, "encoder_b4096": encoder, "full_run": full and {
        "train_seconds": full["train_seconds"], "samples_per_s": full["samples_per_s"]}}  # fmt: skip
    json_path, md_path = write_results("ae_throughput", payload, "\n".join(lines), args.out)
    print(f"wrote {md_path} and {json_path}")


if __name__ == "__main__":
    main()
