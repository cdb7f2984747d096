"""Pictures of episodes (matplotlib, headless)."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from aenav.evaluation.rollout import OUTCOMES, Episodes
from aenav.task import NavConfig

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
    fig, axes = plt.subplots(rows, cols, figsize=(3 * cols, 3 * rows + 0.4), squeeze=False)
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
        ax.add_patch(plt.Circle(episodes.target[k].cpu().numpy(), config.goal_radius, color="tab:green", alpha=0.8))
        ax.set_xlim(0, size)
        ax.set_ylim(0, size)
        ax.set_title(f"{outcome} · {steps} steps", fontsize=9)
        ax.set_axis_on()
        ax.set_xticks([])
        ax.set_yticks([])
    if title:
        fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_plan(grid, result: dict, path: str | Path, map_size: float = 4.0) -> Path:
    """One map: obstacles (y up), start, goal, the policy's path and the A* reference path."""
    fig, ax = plt.subplots(figsize=(5, 5))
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
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
