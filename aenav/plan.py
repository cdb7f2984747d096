"""``aenav plan``: run a trained policy (or a baseline) on a user's map, from a start to a goal.

    aenav plan --checkpoint outputs/train/<run>/agent.pt --map room.map --start 0.5,0.5 --goal 3.5,3.5 \\
               --out path.json --plot path.png

The map (MovingAI ``.map``, ``.npy`` or PNG; dark = occupied) is placed centred on the
policy's grid. ``--checkpoint`` may also name a baseline: straight, astar, apf; ``shield:SPEC``
puts the safety filter of ``aenav.shield`` around either.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import torch

from aenav.evaluation.policies import load_policy
from aenav.evaluation.rollout import rollout
from aenav.plots import plot_plan
from aenav.task import NavConfig, NavTask, load_map, place_centered
from aenav.task.octile import reference_length, reference_path
from aenav.task.outcomes import OUTCOMES

OUTCOME_WORDS = {"success": "reached the goal", "collision": "collided", "out_of_map": "left the map",
                 "truncated": "timed out"}  # fmt: skip


def parse_point(text: str, name: str, grid: torch.Tensor, map_size: float) -> torch.Tensor:
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError as err:
        raise SystemExit(f"aenav plan: --{name} must be 'x,y' in metres, got {text!r}") from err
    if not (0 <= x < map_size and 0 <= y < map_size):
        raise SystemExit(f"aenav plan: --{name} {x},{y} lies outside the {map_size}×{map_size} m map")
    n = grid.shape[-1]
    i, j = int(y // (map_size / n)), int(x // (map_size / n))
    if grid[i, j] > 0.5:
        raise SystemExit(f"aenav plan: --{name} {x},{y} lies inside an obstacle (cell row {i}, column {j})")
    return torch.tensor([[x, y]])


def load_planner(spec: str):
    """A baseline by name or a trained ``agent.pt``, with the grid and map size it plans on."""
    try:
        _, planner = load_policy(spec)
    except (FileNotFoundError, ValueError) as err:
        raise SystemExit(f"aenav plan: --checkpoint: {err}") from err
    config = NavConfig()
    return planner, getattr(planner, "grid_size", config.grid_size), getattr(planner, "map_size", config.map_size)


def plan(args: argparse.Namespace) -> dict:
    planner, grid_size, map_size = load_planner(args.checkpoint)
    try:
        grid = place_centered(load_map(args.map), grid_size, name=str(args.map))
    except (FileNotFoundError, ValueError) as err:
        raise SystemExit(f"aenav plan: --map: {err}") from err
    start = parse_point(args.start, "start", grid, map_size)
    goal = parse_point(args.goal, "goal", grid, map_size)
    cfg = NavConfig(grid_size=grid_size, map_size=map_size)
    task = NavTask(cfg, maps=grid, seed=0)
    episode = rollout(task, planner, state=task.start_at(start, goal, grid[None]), record_obstacles=False)
    outcome, steps = OUTCOMES[int(episode.outcome[0])], int(episode.steps[0])
    path = episode.path[: steps + 1, 0].tolist()
    reference = float(reference_length(grid[None], start, goal, cfg.cell_size)[0])
    length = steps * cfg.step_size
    return {
        "outcome": outcome, "steps": steps, "length_m": length, "reference_m": reference,
        "ratio": length / reference if outcome == "success" and reference != float("inf") else None,
        "start": start[0].tolist(), "goal": goal[0].tolist(), "map": str(args.map), "checkpoint": str(args.checkpoint),
        "path": path, "astar_path": reference_path(grid, start, goal, cfg.cell_size).tolist()
        if reference != float("inf") else None, "grid": grid,
    }  # fmt: skip


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="aenav plan", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    parser.add_argument("--checkpoint", required=True,
                        help="agent.pt (or run dir), or straight / astar / apf; shield:SPEC filters it")  # fmt: skip
    parser.add_argument("--map", required=True, type=Path, help="MovingAI .map, .npy or .png")
    parser.add_argument("--start", required=True, help="x,y in metres")
    parser.add_argument("--goal", required=True, help="x,y in metres")
    parser.add_argument("--out", type=Path, help="write the path as JSON here")
    parser.add_argument("--plot", type=Path, help="write a picture here (PNG)")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    result = plan(args)
    grid = result.pop("grid")
    ratio = "–" if result["ratio"] is None else f"{result['ratio']:.3f}"
    reference = "no path exists" if result["reference_m"] == float("inf") else f"{result['reference_m']:.2f} m"
    print(f"{OUTCOME_WORDS[result['outcome']]} after {result['steps']} steps, {result['length_m']:.2f} m "
          f"(A* reference {reference}, ratio {ratio})")  # fmt: skip
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=2) + "\n")
        print(f"path: {args.out}")
    if args.plot:
        plot_plan(grid, result, args.plot)
        print(f"picture: {args.plot}")


if __name__ == "__main__":
    main()
