"""Does the tracked bound as the forecaster's input make it accurate inside the bound? A feasibility check (issue 15).

``levers/boxed_accuracy/``: where the bound boxes a robot in, obstacles occupy a few of its dozens of cells, and the
learned forecast, which sees only the grids, flags most of the bound while missing some of those few. A forecaster
that also sees the tracked bound (``aenav.shield.binned``: where every motion hypothesis consistent with the grids
puts the obstacles 1–3 steps on) has the tracker's association done for it and only has to rank cells inside it.
Here the configuration's network (16 channels, dilations [1, 2, 3, 4]) is trained twice the same way, on the same
sequences, with and without the bound's three planes as extra input channels (the configuration's recipe: 6,000
updates on speed-mixed scatter maps), and both are scored on held-out sequences at 1 m/s inside the whole-map
tracked bound: the share of the cells obstacles truly occupy that the forecast flags (recall), and the share of the
bound's cells it flags, per threshold and step ahead. No planner uses the bound-fed network yet: this says whether
it is worth building (its inputs at decision time, its training in ``aenav.forecast``).

    python sota_runs/navigation/levers/bound_input/run.py   # -> bound_input/eval.{md,json}

Sequences: the first :data:`SKIP` grids of each are left out (the tracks start at the fourth grid); the bound is the
tracked one alone, on the whole map, carried from grid to grid as the planners carry it.
"""

from __future__ import annotations

import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import torch
from torch import nn

from aenav.forecast.config import ForecastConfig
from aenav.forecast.data import obstacle_sequences
from aenav.forecast.model import forecast_inputs
from aenav.forecast.training import fresh_sequences
from aenav.shield.binned import track_binned

HERE = Path(__file__).resolve().parent
CONFIG = ForecastConfig(speed_mix=4, channels=16, dilations=[1, 2, 3, 4], updates=6000)
"""The configuration's forecaster's training (``sota_runs/navigation/run.sh``'s ``train_forecaster``)."""
UPDATES = CONFIG.updates
SKIP = 7
"""Grids of a sequence before its first window's newest: the tracks start at the fourth, the forecaster reads eight."""
EVAL_SEQUENCES = 32
THRESHOLDS = (0.1, 0.03, 0.01, 0.003, 0.001)
STEPS = (1, 2, 3)


def bounds(sequences: torch.Tensor) -> torch.Tensor:
    """``[S, T + 1, 3, N, N]`` bool: the tracked bound 1–3 steps after each grid (False before the fourth)."""
    out = torch.zeros(*sequences.shape[:2], len(STEPS), *sequences.shape[2:], dtype=torch.bool)
    frames, prior = [], None
    for t in range(sequences.shape[1]):
        frames = [*frames[-(CONFIG.depth - 1) :], sequences[:, t]]
        if len(frames) > 3:
            prior = track_binned(frames, prior=prior)
            out[:, t] = torch.stack(prior.bound(STEPS), 1)
    return out


def batch(sequences: torch.Tensor, bound: torch.Tensor | None, rows: torch.Tensor, ends: torch.Tensor, fed: bool):
    """Inputs (the bound's planes too where ``fed``), targets and the bound, for sequence ``rows[p]`` to ``ends[p]``."""
    index = ends[:, None] + torch.arange(-CONFIG.depth + 1, 1)
    x = forecast_inputs(sequences[rows[:, None], index], ends + 1)
    here = None if bound is None else bound[rows, ends]
    if fed:
        x = torch.cat((x, here.to(x.dtype)), 1)
    y = sequences[rows[:, None], ends[:, None] + torch.arange(1, CONFIG.horizon + 1)]
    return x, y, here


def network(fed: bool) -> nn.Module:
    width, layers = 2 * CONFIG.depth + 1 + (len(STEPS) if fed else 0), []
    for d in CONFIG.dilations:
        layers += [nn.Conv2d(width, CONFIG.channels, 3, padding=d, dilation=d), nn.ReLU()]
        width = CONFIG.channels
    return nn.Sequential(*layers, nn.Conv2d(width, CONFIG.horizon, 1))


def train(fed: bool) -> tuple[nn.Module, float]:
    """As ``aenav.forecast.training.train_forecaster`` trains, the same sequences and windows for both rows (one
    process and thread each)."""
    torch.set_num_threads(1)
    torch.manual_seed(CONFIG.seed)
    sequences_generator, windows_generator = (torch.Generator().manual_seed(CONFIG.seed) for _ in range(2))
    net = network(fed)
    optimiser = torch.optim.Adam(net.parameters(), lr=CONFIG.lr)
    loss_fn = nn.BCEWithLogitsLoss()
    started = time.time()
    for update in range(UPDATES):
        if update % CONFIG.refresh_every == 0:
            sequences = fresh_sequences(CONFIG, update // CONFIG.refresh_every, sequences_generator)
            bound = bounds(sequences) if fed else None  # (the grids' row reads no bound)
        for group in optimiser.param_groups:
            group["lr"] = CONFIG.lr if update < 0.7 * UPDATES else CONFIG.lr_final
        rows = torch.randint(sequences.shape[0], (CONFIG.batch_size,), generator=windows_generator)
        ends = torch.randint(
            SKIP, sequences.shape[1] - CONFIG.horizon, (CONFIG.batch_size,), generator=windows_generator
        )
        x, y, _ = batch(sequences, bound, rows, ends, fed)
        loss = loss_fn(net(x), y)
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
    return net.eval(), time.time() - started


@torch.no_grad()
def score(net: nn.Module, fed: bool, sequences: torch.Tensor, bound: torch.Tensor) -> dict[str, float]:
    ends = torch.arange(SKIP, sequences.shape[1] - CONFIG.horizon)
    rows = torch.arange(sequences.shape[0]).repeat_interleave(len(ends))
    x, y, here = batch(sequences, bound, rows, ends.repeat(sequences.shape[0]), fed)
    p = torch.sigmoid(torch.cat([net(part) for part in x.split(256)]))
    truth = y > 0.5
    out = {"bce": [round(nn.functional.binary_cross_entropy(p[:, k], y[:, k]).item(), 5) for k in range(len(STEPS))],
           "outside_bound": int((truth & ~here).sum())}  # fmt: skip
    for tau in THRESHOLDS:
        flagged = p > tau
        out[f"recall_{tau:g}"] = [
            round(((truth & flagged)[:, k].sum() / truth[:, k].sum()).item(), 4) for k in range(3)
        ]
        out[f"bound_flagged_{tau:g}"] = [round(((here & flagged)[:, k].sum() / here[:, k].sum()).item(), 4)
                                         for k in range(3)]  # fmt: skip
    out["bound_per_truth"] = [round((here[:, k].sum() / truth[:, k].sum()).item(), 2) for k in range(3)]
    return out


def main() -> None:
    torch.set_num_threads(1)
    held_out = obstacle_sequences(CONFIG, 1.0, CONFIG.eval_seed, batch=EVAL_SEQUENCES)
    held_bound = bounds(held_out)
    with ProcessPoolExecutor(2) as pool:
        trained = list(pool.map(train, (False, True)))
    rows = [{"bound_input": fed, "wall_s": round(seconds, 1), **score(net, fed, held_out, held_bound)}
            for fed, (net, seconds) in zip((False, True), trained, strict=True)]  # fmt: skip
    command = "python sota_runs/navigation/levers/bound_input/run.py"
    (HERE / "eval.json").write_text(json.dumps({"command": command, "updates": UPDATES, "rows": rows}, indent=1))
    head = " | ".join(f"τ = {t:g}: recall / bound flagged" for t in THRESHOLDS)
    lines = [f"# {__doc__.splitlines()[0]}", "",
             f"`{command}` (torch {torch.__version__}, one thread): {UPDATES:,} updates each, the same sequences and "
             f"windows; held-out: {EVAL_SEQUENCES} sequences of `forecast.eval_seed` at 1 m/s, every window from the "
             f"grid {SKIP + 1} on; recall and the bound's share flagged are counted in the whole-map tracked bound. "
             "Both rows are trained side by side, one process each.", "",
             f"| bound as input | wall (s) | step k | BCE | bound cells per occupied cell | cells outside the bound | "
             f"{head} |",
             "| --- | ---: | ---: | ---: | ---: | ---: |" + " ---: |" * len(THRESHOLDS)]  # fmt: skip
    for row in rows:
        for k in range(3):
            cells = [f"{100 * row[f'recall_{t:g}'][k]:.1f}% / {100 * row[f'bound_flagged_{t:g}'][k]:.1f}%"
                     for t in THRESHOLDS]  # fmt: skip
            lines.append(f"| {'yes' if row['bound_input'] else 'no'} | {row['wall_s']:.0f} | {k + 1} | "
                         f"{row['bce'][k]:.4f} | {row['bound_per_truth'][k]:.2f} | {row['outside_bound']} | "
                         + " | ".join(cells) + " |")  # fmt: skip
    (HERE / "eval.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {HERE / 'eval.md'}", file=sys.stderr)


if __name__ == "__main__":
    main()
