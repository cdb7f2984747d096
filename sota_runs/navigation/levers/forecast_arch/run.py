"""Which forecaster is accurate enough to trust (issue 15): short trainings of the obstacle forecaster,
one change each, measured on the same held-out sequences.

    python sota_runs/navigation/levers/forecast_arch/run.py [train|table|all]   # -> forecast_arch/eval.{md,json}

The fallback lever (``levers/forecast/fallback.md``) showed that the forecast is trusted exactly where
the sound bound cannot help, so what counts is its recall one step ahead: the share of the cells that
obstacles do reach which it flags above the fallback's threshold, at how many flagged cells per such
cell. The committed forecaster's training loss is flat from a few hundred updates on, so the rows
differ in what the network can represent and in the speeds its batches mix, not in how long it
trains (with one v_max per batch of sequences, the last batches' speed is the one a network
favours: ``forecast.speed_mix`` draws several per batch): each row trains
``UPDATES`` updates (``aenav train-forecast``, one thread, two rows at a time), and the committed
``sota_runs/navigation/forecast/seed0`` (6,000 updates) is measured beside them. Training-like
sequences only (``forecast.eval_seed``, scatter maps), never the evaluation suites. Each row keeps
its ``metrics.json`` and ``.hydra/``; its ``forecast.pt`` is committed only where another command reads it
(``frames_mixed_speeds``: the fallback lever; ``narrow_16_mixed_speeds``: the forecast ablation's row 7;
``narrow_mixed_speeds``: the benchmarks before the configuration took the narrow network). The final forecasters are
measured beside them: the configuration's (``narrow_16_mixed_speeds`` at 6,000 updates) and the former one's
(``frames_mixed_speeds`` at 6,000, ``levers/narrow_boxed/``). ``train`` trains the rows without a ``metrics.json``:
delete a row's folder to train it again
(on another CPU the same seed trains to slightly other weights: the narrow rows, retrained on 2026-12-24 when
their weights had been lost with a machine, moved their held-out BCE by about 1 %).
"""

from __future__ import annotations

import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import torch
from omegaconf import OmegaConf

from aenav.forecast import ForecastConfig, ForecastNet, load_forecaster
from aenav.forecast.training import evaluate

OUT = Path(__file__).parent
UPDATES = 1500
ROWS = {
    "frames": [],
    "frames_5_layers": ["forecast.dilations=[1,2,4,2,1]"],
    "velocity_bank": ["forecast.velocity_bank=9"],
    "velocity_bank_3_layers": ["forecast.velocity_bank=9", "forecast.dilations=[1,2,1]"],
    "frames_mixed_speeds": ["forecast.speed_mix=4"],
    "velocity_bank_mixed_speeds": ["forecast.velocity_bank=9", "forecast.speed_mix=4"],
    # Cheaper networks for the latency targets: the search reads the forecast within 4 cells of the robot, and an
    # obstacle that can get there in 3 steps was within 7 + 3 cells 7 grids ago, so a receptive field of 10 cells
    # (not 15) sees every such obstacle; the windowed forecast (probabilities_around) then reads 29 cells, not 39.
    "narrow_mixed_speeds": ["forecast.speed_mix=4", "forecast.dilations=[1,2,3,4]"],
    "narrow_16_mixed_speeds": ["forecast.speed_mix=4", "forecast.dilations=[1,2,3,4]", "forecast.channels=16"],
}
"""Row -> overrides of ``conf/forecast/default.yaml`` (``frames``: the committed architecture)."""
COMMITTED = Path("sota_runs/navigation/forecast/seed0")
FINAL = Path("sota_runs/navigation/final/forecast/seed0")
"""The final reports' forecaster: ``narrow_16_mixed_speeds`` trained 6,000 updates (``run.sh forecast``)."""
FORMER = Path("sota_runs/navigation/forecast_ablation/11_wide_forecaster")
"""The final reports' forecaster until ``levers/narrow_boxed/``: ``frames_mixed_speeds`` trained 6,000 updates."""


def train(row: str) -> None:
    run = OUT / row
    if (run / "metrics.json").is_file():
        print(f"done already: {run}", file=sys.stderr)
        return
    command = [sys.executable, "-m", "aenav.forecast.train", f"forecast.updates={UPDATES}", "forecast.seed=0",
               *ROWS[row], "logger=none", f"hydra.run.dir={run}"]  # fmt: skip
    with open(OUT / f"{row}.log", "w") as log:
        subprocess.run(command, check=True, stdout=log, stderr=subprocess.STDOUT)
    (OUT / f"{row}.log").unlink()


def numbers(run: Path) -> dict:
    """A row's held-out figures (its ``metrics.json``) and its network's size (from its config). The
    committed forecaster predates the recall figures: its checkpoint is evaluated for them."""
    metrics = json.loads((run / "metrics.json").read_text())
    if "recall10_v1_k1" in metrics:
        config = ForecastConfig(**OmegaConf.to_container(OmegaConf.load(run / ".hydra" / "config.yaml"))["forecast"])
    else:
        net = load_forecaster(run)
        config, metrics = net.config, {**metrics, **evaluate(net, net.config)}
    return {"params": sum(p.numel() for p in ForecastNet(config).parameters()), **metrics}


def table() -> None:
    torch.set_num_threads(1)
    runs = {"committed (6,000 updates)": COMMITTED, **{row: OUT / row for row in ROWS},
            "former final seed 0 (`frames_mixed_speeds`, 6,000 updates)": FORMER,
            "final seed 0 (`narrow_16_mixed_speeds`, 6,000 updates)": FINAL}  # fmt: skip
    rows = []
    for name, run in runs.items():
        overrides = " ".join(f"`{o}`" for o in ROWS.get(name, [])) or "(none)"
        six = "`forecast.updates=6000`"
        named = {COMMITTED: "(committed)", FORMER: f"`forecast.speed_mix=4` {six}",
                 FINAL: " ".join(f"`{o}`" for o in ROWS["narrow_16_mixed_speeds"]) + f" {six}"}  # fmt: skip
        overrides = named.get(run, overrides)
        rows.append({"row": name, "overrides": overrides, **numbers(run)})
    command = "python sota_runs/navigation/levers/forecast_arch/run.py" + "".join(f" {a}" for a in sys.argv[1:])
    (OUT / "eval.json").write_text(json.dumps({"command": command, "rows": rows}, indent=1) + "\n")
    head = ("| row | overrides | parameters | updates | wall (s) | BCE 1 step, 0.5 / 1 m/s | BCE 3 steps, 0.5 / 1 m/s "
            "| recall > 0.1, 1 m/s (flagged per cell reached) | recall > 0.3, 1 m/s (flagged) |")  # fmt: skip
    lines = [
        "# The forecaster: which network is accurate enough to trust",
        "",
        f"Command: `{command}`. Held-out sequences of `forecast.eval_seed` (scatter maps, v_max 0.5 and 1 m/s), the",
        "same for every row; recall: the share of the cells that obstacles occupy one step later that the forecast",
        "flags above the threshold, and in brackets how many cells it flags per such cell. Wall time beside other",
        "runs on the 2-core CPU.",
        "",
        head,
        "| --- | --- | ---: | ---: | ---: | --- | --- | --- | --- |",
    ]
    for r in rows:
        lines.append(
            f"| {r['row']} | {r['overrides']} | {r['params']:,} | {r['updates']:,} | {r['wall_s']:.0f} "
            f"| {r['bce_v0.5_k1']:.4f} / {r['bce_v1_k1']:.4f} | {r['bce_v0.5_k3']:.4f} / {r['bce_v1_k3']:.4f} "
            f"| {100 * r['recall10_v1_k1']:.1f}% ({r['flagged10_v1_k1']:.2f}) "
            f"| {100 * r['recall30_v1_k1']:.1f}% ({r['flagged30_v1_k1']:.2f}) |"
        )
    (OUT / "eval.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {OUT / 'eval.md'}", file=sys.stderr)


def main() -> None:
    what = sys.argv[1] if len(sys.argv) > 1 else "all"
    if what not in ("train", "table", "all"):
        raise SystemExit(f"usage: {sys.argv[0]} [train|table|all], got {what!r}")
    if what in ("train", "all"):
        with ThreadPoolExecutor(2) as pool:
            list(pool.map(train, ROWS))
    if what in ("table", "all"):
        table()


if __name__ == "__main__":
    main()
