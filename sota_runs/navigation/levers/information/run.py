"""Where the collisions at 1 m/s come from, and how much a planner must know to avoid them (issue 15).

The moving suites' failures are collisions. Three measurements, on training-like episodes (env seeds 7
and 8, 1000 episodes each at v_max = 1 m/s; never the evaluation suites' seeds nor the MovingAI maps):

1. *Anatomy.* ``forecast`` (``final/forecast/seed0``, alone) is rolled out with a record of every
   decision: how deep its chosen branch survived the bound (0 to 3), whether any truly occupied cell
   near the robot after the step lay outside the first step's bound (the bound is sound: never,
   ``tests/shield/test_tracked.py``), and at each collision whether the obstacle had entered the cell
   the robot stood in (its step starts there, so no heading escapes it at that decision).
2. *Information.* A privileged planner: the oracle's search (3 steps, 8 headings plus the target's,
   beam 16) against boxes around the true obstacle states, place ± dp cells and velocity ± dv cells per
   step per axis, rolled forward with the task's own motion (reflections included), 81 samples per
   obstacle. dp = dv = 0 is the truth; the tracked bound's own spread (3.) sits near dp = 0.5, dv = 0.19.
3. *What the grids allow.* The tracked bound's carried hulls (``predictive_tracked`` on env seed 7's
   episodes, 200 robots, steps 10 to 29): per source and axis, the width of the place in its cell and of
   the velocity, and the extent two steps ahead of the boxes that paint the bound. Beside it, what a
   run of T grids allows at best on one axis: the exact set of (place, velocity) on a 201 × 401 lattice
   whose cells match an obstacle's T cells (its association known, no reflection), 400 random motions.

    python sota_runs/navigation/levers/information/run.py [--jobs 2]   # -> information/eval.{md,json}

One thread per job; a run that stops keeps its parts in ``eval.json`` and the next measures the rest.
"""

from __future__ import annotations

import itertools
import json
import sys
import time
from pathlib import Path

import torch

from aenav.planners import TrackedPlanner
from aenav.planners.forecast import ForecastPlanner
from aenav.planners.search import euclidean_cost, search_headings
from aenav.task import NavConfig, NavTask
from aenav.task.obstacles import move_obstacles, rasterise
from aenav.task.outcomes import outcome_index

SEEDS, EPISODES, SPEED = (7, 8), 1000, 1.0
FORECAST = "sota_runs/navigation/forecast_ablation/11_wide_forecaster"  # the forecaster of its time
BOXES = ((0.0, 0.0), (0.5, 0.0), (0.25, 0.1), (0.5, 0.1))
"""(dp, dv) of the privileged planner's boxes, in cells and cells per step."""
sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder
from predictive_risk.run import parse_jobs, run_side_by_side, write_lever  # noqa: E402


class Recorded(ForecastPlanner):
    """``forecast`` keeping how deep its chosen branches survived the bound."""

    def _boxed_in(self, task, position, target, blocked, cost, penalty, heading, survived, moving) -> None:
        self.survived = survived.clone()
        super()._boxed_in(task, position, target, blocked, cost, penalty, heading, survived, moving)


def anatomy(seed: int) -> dict:
    """Part 1 on one env seed: ``forecast``'s episodes, its decisions recorded."""
    task = NavTask(NavConfig(moving=True, v_max=SPEED), seed=seed)
    planner = Recorded.load(FORECAST, static_horizon=3, boxed_scale=1.0)
    state = task.reset(EPISODES)
    planner.reset(EPISODES)
    n, cell = task.config.grid_size, task.config.cell_size
    following = torch.arange(EPISODES)
    outcome = torch.full((EPISODES,), -1)
    survived = torch.full((task.config.max_steps, EPISODES), -1)
    misses = own_hits = 0
    collisions = []
    cells = torch.arange(n)
    for t in range(task.config.max_steps):
        part = state.rows(following)
        heading = torch.zeros(EPISODES)
        heading[following] = planner.act(part.grid, part.position, part.target)
        survived[t, following] = planner.survived
        bound = torch.zeros(EPISODES, n, n, dtype=torch.bool)
        bound[following] = planner.searched[0] > 0.5
        before = (state.position / cell).floor().long().clamp(0, n - 1).flip(-1)
        state, result = task.step(state, heading)
        occupied = state.grid > 0.5
        rows = torch.arange(EPISODES)
        own = occupied[rows, before[:, 0], before[:, 1]]
        after = (state.position / cell).floor().long().clamp(0, n - 1).flip(-1)
        near = ((cells[None, :, None] - after[:, None, None, 0]).abs() <= 2) & (
            (cells[None, None, :] - after[:, None, None, 1]).abs() <= 2
        )
        near[rows, before[:, 0], before[:, 1]] = False  # the exempt cell: the robot is in it
        alive = outcome < 0
        misses += int((alive & (occupied & near & ~bound).flatten(1).any(1)).sum())
        now = outcome_index(result.success, result.collision, result.out_of_map, result.truncated)
        ended = alive & (now >= 0)
        for i in (ended & result.collision).nonzero().squeeze(1).tolist():
            own_hits += bool(own[i])
            collisions.append({"episode": i, "step": t + 1, "own_cell": bool(own[i]),
                               "survived": survived[max(0, t - 5) : t + 1, i].tolist()})  # fmt: skip
        outcome = torch.where(ended, now, outcome)
        if not (outcome < 0).any():
            break
        if ended.any():
            planner.keep((outcome < 0)[following])
            following = (outcome < 0).nonzero().squeeze(1)
    before_last = [c["survived"][-2] for c in collisions if len(c["survived"]) > 1]
    return {"seed": seed, "episodes": EPISODES, "collisions": len(collisions), "own_cell": own_hits,
            "bound_misses": misses, "boxed_in_before": sum(s < 3 for s in before_last),
            "detail": collisions}  # fmt: skip


class Boxes:
    """Privileged: the oracle's search against boxes around the true obstacle states (part 2)."""

    privileged = True

    def __init__(self, dp: float, dv: float, horizon: int = 3) -> None:
        self.dp, self.dv, self.horizon = dp, dv, horizon
        grid = torch.linspace(-1, 1, 3)
        self.offsets = torch.tensor(list(itertools.product(grid, grid, grid, grid)))  # [81, 4]

    def reset(self, batch_size: int | None = None) -> None:
        pass

    def act_privileged(self, state, config: NavConfig) -> torch.Tensor:
        task, cell = NavTask(config), config.cell_size
        batch, k, _ = state.obstacles.shape
        s = len(self.offsets)
        place = state.obstacles[:, :, None] + self.offsets[:, :2] * self.dp * cell
        speed = state.velocities[:, :, None] + self.offsets[:, 2:] * self.dv * cell / config.dt
        place = place.clamp(1e-4, config.map_size - 1e-4).reshape(batch, k * s, 2)
        speed = speed.reshape(batch, k * s, 2)
        active = state.active[:, :, None].expand(batch, k, s).reshape(batch, k * s)
        blocked = []
        for _ in range(self.horizon):
            place, speed = move_obstacles(place, speed, config.dt, config.map_size)
            blocked.append(rasterise(place, active, config.grid_size, cell))
        own = (state.position / cell).floor().long().clamp(0, config.grid_size - 1).flip(-1)
        blocked[0][torch.arange(batch), own[:, 0], own[:, 1]] = 0.0  # the robot's cell: it must leave it
        heading, _ = search_headings(task, state.position, state.target, blocked, euclidean_cost(state.target),
                                     branching=8, beam=16)  # fmt: skip
        return heading


def boxes(dp: float, dv: float, seed: int) -> dict:
    from aenav.evaluation.rollout import rollout

    episodes = rollout(NavTask(NavConfig(moving=True, v_max=SPEED), seed=seed), Boxes(dp, dv), EPISODES,
                       record_obstacles=False)  # fmt: skip
    return {"dp": dp, "dv": dv, "seed": seed, **episodes.rates()}


def hull_widths(batch: int = 200) -> dict:
    """Part 3, the tracker's side: its carried hulls' widths and painted extent two steps ahead."""
    task = NavTask(NavConfig(moving=True, v_max=SPEED), seed=SEEDS[0])
    planner = TrackedPlanner(track_bins=None)
    state = task.reset(batch)
    planner.reset(batch)
    widths, extents = {True: [], False: []}, {True: [], False: []}
    for t in range(30):
        heading = planner.act(state.grid, state.position, state.target)
        tracks = planner.history._tracks
        if tracks is not None and t >= 10:
            hull = tracks.hull.view(-1, 2, 4)
            width = torch.stack([hull[..., 1] - hull[..., 0], hull[..., 3] - hull[..., 2]], -1)  # [M, axis, 2]
            box = tracks.boxes.view(-1, 2, 4)
            index = tracks.source[:, None].expand(-1, 2)
            low = torch.full((len(tracks.cells), 2), torch.inf).scatter_reduce(
                0, index, box[..., 0] + 2 * box[..., 2], "amin"
            )
            high = torch.full((len(tracks.cells), 2), -torch.inf).scatter_reduce(
                0, index, box[..., 1] + 2 * box[..., 3], "amax"
            )
            for carried in (True, False):
                mine = tracks.carried == carried
                widths[carried].append(width[mine])
                extents[carried].append((high - low)[mine])
        state, _ = task.step(state, heading)
    out = {}
    for carried in (True, False):
        width, extent = torch.cat(widths[carried]), torch.cat(extents[carried])
        extent = extent[torch.isfinite(extent)]
        out["carried" if carried else "afresh"] = {
            "sources_axes": len(width) * 2, "place_width_median": width[..., 0].median().item(),
            "velocity_width_median": width[..., 1].median().item(), "extent_2_median": extent.median().item(),
            "extent_2_p90": extent.quantile(0.9).item(),
        }  # fmt: skip
    return out


def exact_extent(runs: tuple[int, ...] = (3, 5, 8, 12, 20), motions: int = 400) -> dict:
    """Part 3, what the grids allow: the exact (place, velocity) set on one axis, association known."""
    generator = torch.Generator().manual_seed(0)
    place, velocity = torch.linspace(0, 1, 201)[:, None], torch.linspace(-1, 1, 401)[None, :]
    out = {}
    for frames in runs:
        extent, spread = [], []
        for _ in range(motions):
            v = torch.rand((), generator=generator) * 2 - 1
            x = torch.rand((), generator=generator) * 10 + 20
            seen = torch.floor(x - v * torch.arange(frames))  # now, one step back, ...
            ok = torch.ones(201, 401, dtype=torch.bool)
            for j in range(1, frames):
                ok &= torch.floor(seen[0] + place - velocity * j) == seen[j]
            ahead = (place + 2 * velocity).expand(201, 401)[ok]
            extent.append(ahead.max() - ahead.min())
            spread.append(velocity.expand(201, 401)[ok].max() - velocity.expand(201, 401)[ok].min())
        extent, spread = torch.stack(extent), torch.stack(spread)
        out[frames] = {"extent_2_median": extent.median().item(), "extent_2_p90": extent.quantile(0.9).item(),
                       "velocity_width_median": spread.median().item()}  # fmt: skip
    return out


def run_part(part: str, *args) -> dict:
    torch.set_num_threads(1)
    clock = time.time()
    result = {"anatomy": anatomy, "boxes": boxes, "widths": lambda: {"tracked": hull_widths(),
              "exact": exact_extent()}}[part](*args)  # fmt: skip
    print(part, args, flush=True)
    return {"part": part, "args": list(args), "result": result, "seconds": round(time.time() - clock)}


def table(done: list[dict], command: str, seconds: float) -> list[str]:
    lines = [f"`{command}` (torch {torch.__version__}, one thread per job, {seconds:.0f} s on a shared machine). "
             f"{EPISODES} episodes per env seed ({', '.join(map(str, SEEDS))}: training-like seeds, not the evaluation "
             f"suites), v_max = {SPEED:g} m/s.", ""]  # fmt: skip
    anat = [d["result"] for d in done if d["part"] == "anatomy"]
    if anat:
        lines += ["## 1. Anatomy of `forecast`'s collisions (alone)", "",
                  "| env seed | collisions | the obstacle entered the robot's cell | the decision before had no branch "
                  "surviving the horizon | decisions where a truly occupied cell lay outside the bound |",
                  "| ---: | ---: | ---: | ---: | ---: |"]  # fmt: skip
        for a in anat:
            lines.append(f"| {a['seed']} | {a['collisions']} | {a['own_cell']} | {a['boxed_in_before']} | "
                         f"{a['bound_misses']} |")  # fmt: skip
        lines.append("")
    box = [d["result"] for d in done if d["part"] == "boxes"]
    if box:
        lines += ["## 2. A privileged search against boxes around the true states", "",
                  "| place ± (cells) | velocity ± (cells/step) | " + " | ".join(f"seed {s}" for s in SEEDS) + " |",
                  "| ---: | ---: | " + " | ".join("---:" for _ in SEEDS) + " |"]  # fmt: skip
        for dp, dv in BOXES:
            cells = []
            for seed in SEEDS:
                r = next((b for b in box if (b["dp"], b["dv"], b["seed"]) == (dp, dv, seed)), None)
                cells.append("" if r is None else f"{100 * r['success']:.1f} ({100 * r['collision']:.1f})")
            lines.append(f"| {dp:g} | {dv:g} | " + " | ".join(cells) + " |")
        lines += ["", "Success (collision) in %.", ""]
    widths = [d["result"] for d in done if d["part"] == "widths"]
    if widths:
        w = widths[0]
        lines += ["## 3. What the tracked bound knows, and what the grids allow", "",
                  "| tracked sources | source-axes | place width (cells) | velocity width (cells/step) | "
                  "extent 2 steps ahead, median | p90 |", "| --- | ---: | ---: | ---: | ---: | ---: |"]  # fmt: skip
        for name, v in w["tracked"].items():
            lines.append(f"| {name} | {v['sources_axes']} | {v['place_width_median']:.2f} | "
                         f"{v['velocity_width_median']:.2f} | {v['extent_2_median']:.2f} | "
                         f"{v['extent_2_p90']:.2f} |")  # fmt: skip
        lines += ["", "| grids seen (exact set, association known) | velocity width | extent 2 steps ahead, "
                  "median | p90 |", "| ---: | ---: | ---: | ---: |"]  # fmt: skip
        for frames, v in w["exact"].items():
            lines.append(f"| {frames} | {v['velocity_width_median']:.2f} | {v['extent_2_median']:.2f} | "
                         f"{v['extent_2_p90']:.2f} |")  # fmt: skip
        lines.append("")
    return lines


def main() -> None:
    jobs = parse_jobs(__doc__)
    out = Path(__file__).parent
    command = "python sota_runs/navigation/levers/information/run.py"
    order = [("widths",)] + [("anatomy", s) for s in SEEDS] + [("boxes", dp, dv, s) for dp, dv in BOXES for s in SEEDS]
    done: dict[tuple, dict] = {}
    if (out / "eval.json").exists():
        kept = json.loads((out / "eval.json").read_text())
        if kept.get("episodes") == EPISODES and kept.get("forecast") == FORECAST:
            done = {(d["part"], *d["args"]): d for d in kept["parts"]}
    started = time.time()

    def each(key: tuple, row: dict) -> None:
        done[key] = row
        parts = [done[k] for k in order if k in done]
        result = {"command": command, "episodes": EPISODES, "forecast": FORECAST, "parts": parts}
        write_lever(out, "Where the collisions at 1 m/s come from, and what a planner must know",
                    result, table(parts, command, time.time() - started))  # fmt: skip

    run_side_by_side(run_part, [k for k in order if k not in done], jobs, each)
    print(f"wrote {out / 'eval.md'}", file=sys.stderr)


if __name__ == "__main__":
    main()
