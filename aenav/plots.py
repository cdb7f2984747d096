"""Pictures (matplotlib, headless): episodes, plans, convergence curves, path figures, GIFs.

python -m aenav.plots curves outputs/train/<run> [more runs…] --out curves.png   # Fig. 3/4
python -m aenav.plots paths --policy astar,outputs/train/<run>/agent.pt --out paths.png  # Fig. 7
python -m aenav.plots gif --policy astar --v-max 1.0 --out episode.gif
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from matplotlib import colormaps
from matplotlib.figure import Figure
from matplotlib.patches import Circle

from aenav.evaluation.policies import load_policy, split_policies
from aenav.evaluation.rollout import Episodes, rollout
from aenav.task import NavConfig, NavTask
from aenav.task.obstacles import rasterise
from aenav.task.octile import reference_path
from aenav.task.outcomes import OUTCOMES

OUTCOME_COLOURS = {
    "success": "tab:green",
    "collision": "tab:red",
    "out_of_map": "tab:orange",
    "truncated": "tab:purple",
}


def plot_episodes(episodes: Episodes, config: NavConfig, path: str | Path, *, panels: int = 9, title: str = "") -> Path:
    """A grid of panels, one episode each: obstacles (y up), start, target and the path
    coloured by its outcome; on moving maps, the grid at the episode's last step and
    the obstacles' tracks up to it in grey."""
    panels = min(panels, len(episodes.outcome))
    cols = math.ceil(math.sqrt(panels))
    rows = math.ceil(panels / cols)
    fig, axes = _subplots(rows, cols, figsize=(3 * cols, 3 * rows + 0.4), squeeze=False)
    size = config.map_size
    for k, ax in enumerate(axes.flat):
        ax.set_axis_off()
        if k >= panels:
            continue
        steps = int(episodes.steps[k])
        grid = episodes.end_grid if episodes.obstacles is not None else episodes.grid
        ax.imshow(
            grid[k].cpu().numpy(),
            origin="lower",
            extent=(0, size, 0, size),
            cmap="Greys",
            vmin=0,
            vmax=1,
            interpolation="nearest",
        )
        if episodes.obstacles is not None:
            tracks = episodes.obstacles[: steps + 1, k][:, episodes.active[k]].cpu().numpy()
            ax.plot(tracks[..., 0], tracks[..., 1], color="0.6", lw=0.6)
        outcome = OUTCOMES[int(episodes.outcome[k])]
        line = episodes.path[: steps + 1, k].cpu().numpy()
        ax.plot(line[:, 0], line[:, 1], color=OUTCOME_COLOURS[outcome], lw=1.5)
        ax.plot(*line[0], "o", color="tab:blue", ms=5)
        ax.add_patch(Circle(episodes.target[k].cpu().numpy(), config.goal_radius, color="tab:green", alpha=0.8))
        ax.set_xlim(0, size)
        ax.set_ylim(0, size)
        ax.set_title(f"{outcome} · {steps} steps", fontsize=9)
        ax.set_axis_on()
        ax.set_xticks([])
        ax.set_yticks([])
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def plot_plan(grid, result: dict, path: str | Path, map_size: float = 4.0) -> Path:
    """One map: obstacles (y up), start, goal, the policy's path and the A* reference path."""
    fig, ax = _subplots(figsize=(5, 5))
    ax.imshow(grid.cpu().numpy(), origin="lower", extent=(0, map_size, 0, map_size), cmap="Greys", vmin=0, vmax=1,
              interpolation="nearest")  # fmt: skip
    if result.get("astar_path"):
        xs, ys = zip(*result["astar_path"], strict=True)
        ax.plot(xs, ys, "--", color="tab:gray", lw=1.2, label="A* (octile reference)")
    xs, ys = zip(*result["path"], strict=True)
    ax.plot(xs, ys, color=OUTCOME_COLOURS[result["outcome"]], lw=1.8, label=f"policy: {result['outcome']}")
    ax.plot(*result["start"], "o", color="tab:blue", ms=6, label="start")
    ax.plot(*result["goal"], "*", color="tab:green", ms=12, label="goal")
    ax.set_xlim(0, map_size)
    ax.set_ylim(0, map_size)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="upper left", fontsize=7)
    fig.tight_layout()
    return _save(fig, path)


def plot_curves(run_dirs: list[str | Path], path: str | Path) -> Path:
    """Evaluation success rate and steps per episode against training episodes (the paper's
    Fig. 3/4); several runs (seeds) as their mean and min–max band, evaluations aligned by index."""
    import numpy as np

    runs = [json.loads((Path(d) / "metrics.json").read_text())["evaluations"] for d in run_dirs]
    length = min(len(r) for r in runs)
    if length == 0:
        raise ValueError("no evaluations in the given run dirs")
    episodes = np.mean([[e["episodes"] for e in r[:length]] for r in runs], 0)
    fig, axes = _subplots(1, 2, figsize=(10, 3.6))
    for ax, key, label in ((axes[0], "success", "success rate"), (axes[1], "episode_length", "steps per episode")):
        values = np.array([[e[key] for e in r[:length]] for r in runs])
        ax.plot(episodes, values.mean(0), color="tab:blue", label=f"mean of {len(runs)} run(s)")
        ax.fill_between(episodes, values.min(0), values.max(0), color="tab:blue", alpha=0.2, label="min–max")
        ax.set_xlabel("training episodes")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].set_ylim(0, 1)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


_TAB20 = colormaps["tab20"]  # colours enough for every contender of the speeds figure


def plot_success_vs_speed(panels: dict[str, dict[str, list[dict[float, float]]]], path: str | Path, *,
                          dashed: frozenset[str] = frozenset()) -> Path:  # fmt: skip
    """Success rate against obstacle speed, one panel per help (``{title: {contender: [{v_max: success} per
    seed]}}``): each line the seeds' mean with a min–max band (one seed: a plain line). A contender keeps its
    colour from panel to panel, so the help's effect reads across (each panel has its own scale); those in
    ``dashed`` (the classical planners) are dashed."""
    import numpy as np

    names = list(dict.fromkeys(name for series in panels.values() for name in series))
    colours = {name: _TAB20(2 * k % 20 + 2 * k // 20) for k, name in enumerate(names)}  # the strong ten first
    legend_in = 0.17 * math.ceil(len(names) / 3) + 0.25  # the legend's height (inches), under the panels
    height = 3.8 + legend_in
    fig, axes = _subplots(1, len(panels), figsize=(5.2 * len(panels), height), squeeze=False)
    handles = {}
    for ax, (title, series) in zip(axes[0], panels.items(), strict=True):
        for name, seeds in series.items():
            speeds = sorted(set.intersection(*(set(s) for s in seeds)))
            values = np.array([[s[v] for v in speeds] for s in seeds])
            style = "--" if name in dashed else "-"
            (handles[name],) = ax.plot(speeds, values.mean(0), style, marker="o", ms=3, color=colours[name], label=name)
            if len(seeds) > 1:
                ax.fill_between(speeds, values.min(0), values.max(0), color=colours[name], alpha=0.2)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("largest obstacle speed v_max (m/s)")
        ax.set_ylabel("success rate")
        ax.set_ylim(top=1.005)  # each panel its own scale: behind the shield every line is near the top
        ax.grid(alpha=0.3)
    fig.legend([handles[n] for n in names], names, loc="lower center", ncol=3, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, legend_in / height, 1, 1))
    return _save(fig, path)


def plot_paths(policies: dict, path: str | Path, *, episodes: int = 6, seed: int = 7, grid_size: int = 40) -> Path:
    """Six random static maps (the paper's Fig. 7): each policy's path and the A* reference."""
    config = NavConfig(grid_size=grid_size)
    # A fresh task with the same seed for every policy: they all meet the same episodes.
    runs = {name: rollout(NavTask(config, seed=seed), policy, episodes) for name, policy in policies.items()}
    first = next(iter(runs.values()))
    cols = 3
    fig, axes = _subplots(math.ceil(episodes / cols), cols, figsize=(3.3 * cols, 3.3 * math.ceil(episodes / cols)))
    colours = ["tab:blue", "tab:orange", "tab:purple", "tab:brown"]
    size = config.map_size
    for k, ax in enumerate(axes.flat):
        ax.set_axis_off()
        if k >= episodes:
            continue
        ax.set_axis_on()
        ax.imshow(first.grid[k].numpy(), origin="lower", extent=(0, size, 0, size), cmap="Greys", vmin=0, vmax=1,
                  interpolation="nearest")  # fmt: skip
        reference = reference_path(first.grid[k], first.start[k : k + 1], first.target[k : k + 1], config.cell_size)
        ax.plot(reference[:, 0], reference[:, 1], "--", color="tab:gray", lw=1, label="A* reference")
        for colour, (name, run) in zip(colours, runs.items(), strict=False):
            line = run.path[: int(run.steps[k]) + 1, k].numpy()
            outcome = OUTCOMES[int(run.outcome[k])]
            ax.plot(line[:, 0], line[:, 1], color=colour, lw=1.5, label=f"{name}: {outcome}")
        ax.plot(*first.start[k].numpy(), "o", color="tab:blue", ms=5)
        ax.plot(*first.target[k].numpy(), "*", color="tab:green", ms=10)
        ax.set_xlim(0, size)
        ax.set_ylim(0, size)
        ax.set_xticks([])
        ax.set_yticks([])
        ax.legend(fontsize=6, loc="upper left")
    fig.tight_layout()
    return _save(fig, path)


def episode_gif(policy, path: str | Path, *, v_max: float = 1.0, seed: int = 11, fps: int = 10) -> Path:
    """One episode with moving obstacles as an animated GIF (obstacles, robot trail, target)."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    task = NavTask(NavConfig(moving=True, v_max=v_max), seed=seed)
    episode = rollout(task, policy, 1)
    steps, outcome = int(episode.steps[0]), OUTCOMES[int(episode.outcome[0])]
    cfg = task.config
    grids = rasterise(episode.obstacles[: steps + 1, 0], episode.active.expand(steps + 1, -1), cfg.grid_size,
                      cfg.cell_size)  # fmt: skip
    trail = episode.path[: steps + 1, 0]
    size = task.config.map_size
    fig, ax = _subplots(figsize=(4, 4))
    image = ax.imshow(grids[0].numpy(), origin="lower", extent=(0, size, 0, size), cmap="Greys", vmin=0, vmax=1,
                      interpolation="nearest")  # fmt: skip
    ax.plot(*episode.target[0].numpy(), "*", color="tab:green", ms=12)
    (line,) = ax.plot([], [], color=OUTCOME_COLOURS[outcome], lw=1.5)
    (robot,) = ax.plot([], [], "o", color="tab:blue", ms=6)
    ax.set_title(f"v_max = {v_max:g} m/s · {outcome} after {steps} steps", fontsize=9)

    def draw(k):
        image.set_data(grids[k].numpy())
        line.set_data(trail[: k + 1, 0].numpy(), trail[: k + 1, 1].numpy())
        robot.set_data([float(trail[k, 0])], [float(trail[k, 1])])
        return image, line, robot

    animation = FuncAnimation(fig, draw, frames=steps + 1, blit=False)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    animation.save(path, writer=PillowWriter(fps=fps))
    return path


def _subplots(*grid: int, figsize: tuple[float, float], **kwargs):
    """A figure of its own (no pyplot state, no GUI backend: renders headless wherever it runs)."""
    fig = Figure(figsize=figsize)
    return fig, fig.subplots(*grid, **kwargs)


def _save(fig: Figure, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    return path


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m aenav.plots", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    sub = parser.add_subparsers(dest="what", required=True)
    curves = sub.add_parser("curves", help="convergence curves from run dirs (metrics.json)")
    curves.add_argument("runs", nargs="+")
    paths = sub.add_parser("paths", help="paths on six random maps, with the A* reference")
    paths.add_argument("--policy", default="astar", help="comma-separated baselines and/or agent.pt")
    paths.add_argument("--seed", type=int, default=7)
    gif = sub.add_parser("gif", help="an animated episode with moving obstacles")
    gif.add_argument("--policy", default="astar")
    gif.add_argument("--v-max", type=float, default=1.0)
    gif.add_argument("--seed", type=int, default=11)
    for p in (curves, paths, gif):
        p.add_argument("--out", required=True)
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if args.what == "curves":
        out = plot_curves(args.runs, args.out)
    elif args.what == "paths":
        policies = dict(load_policy(spec) for spec in split_policies(args.policy))
        out = plot_paths(policies, args.out, seed=args.seed)
    else:
        out = episode_gif(load_policy(args.policy)[1], args.out, v_max=args.v_max, seed=args.seed)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
