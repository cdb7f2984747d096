"""The shortest route's next waypoint: where replanning A* heads, and the x-axis of the route-frame
action (``env.action=route_frame``), so both read the same route from the same field."""

from __future__ import annotations

import math

import torch

from aenav.task.collision import fan_hits_grid, segment_hits_grid, window_size
from aenav.task.octile import cell_centre, cell_of, descend
from aenav.task.window import cell_offsets, window_around

LOOKAHEAD = 12
"""Path cells ahead among which the farthest visible one is the waypoint."""
FAN_SEGMENTS = 512
"""Above this many candidate segments, :func:`waypoint` tests each robot's as one fan (the work
follows the obstacles near the robot); below it, each in its own window (fewer tensor ops)."""
ROUTE_CLEARANCE = 0.3
"""Cells of clearance the route frame's waypoint keeps: it must be visible with every occupied cell
inflated by this much. Replanning A*'s farthest visible waypoint (no clearance) grazes corners, so a
policy that turns a few degrees off it clips them; with the clearance, such turns stay clear."""


def waypoint(
    field: torch.Tensor,
    grid: torch.Tensor,
    position: torch.Tensor,
    target: torch.Tensor,
    cell_size: float,
    lookahead: int = LOOKAHEAD,
    clearance: float = 0.0,
    moves: torch.Tensor | None = None,
    current: torch.Tensor | None = None,
) -> torch.Tensor:
    """``[B, 2]``: the farthest of the next ``lookahead`` cells of a shortest octile path down
    ``field`` (``[B, N, N]``, towards ``target``'s cell) that ``position`` sees on ``grid`` by the
    env's exact segment test, every occupied cell inflated by ``clearance`` cells; the next path
    cell where none is seen, the target itself once the path reaches its cell, and the target
    where no path exists (nothing better to aim at). ``moves``, ``current``: the field's kept
    :func:`~aenav.task.octile.successors` and where they are current (the same waypoint, fewer ops)."""
    batch, n = grid.shape[0], grid.shape[-1]
    goal, here = cell_of(target, cell_size, n), cell_of(position, cell_size, n)
    path = descend(field, grid, here, lookahead, moves, current)  # [B, K]
    points = cell_centre(path.flatten(), cell_size, n).view(batch, lookahead, 2)
    points = torch.where((path == goal[:, None])[..., None], target[:, None], points)
    # The exact test of the env, on every candidate at once. Path cell k (from 0) lies at most k + 1
    # cells from the robot's along each axis (the target within its cell), and a segment meets
    # cells at most one beyond its end's, plus the clearance.
    reach = lookahead + 2 + math.ceil(clearance)
    tolerance = clearance * cell_size
    if batch * lookahead > FAN_SEGMENTS:
        blocked = fan_hits_grid(position, points, grid, cell_size, reach, tolerance=tolerance)
    else:
        rows = torch.arange(batch, device=grid.device).repeat_interleave(lookahead)
        window = window_size((lookahead + 1) * cell_size, cell_size) + 2 * math.ceil(clearance)
        blocked = segment_hits_grid(position[rows], points.flatten(0, 1), grid, cell_size, window,
                                    tolerance=tolerance, grid_index=rows).view(batch, lookahead)  # fmt: skip
    last = torch.arange(lookahead, device=grid.device).expand(batch, -1)
    choice = torch.where(~blocked, last, -1).amax(1).clamp_min(0)  # none visible: next cell
    point = points[torch.arange(batch, device=grid.device), choice]
    reachable = torch.isfinite(field.flatten(1).gather(1, here[:, None])[:, 0])
    return torch.where(reachable[:, None], point, target)


def route_heading(
    field: torch.Tensor,
    grid: torch.Tensor,
    position: torch.Tensor,
    target: torch.Tensor,
    cell_size: float,
    clearance: float = ROUTE_CLEARANCE,
    moves: torch.Tensor | None = None,
    current: torch.Tensor | None = None,
) -> torch.Tensor:
    """``[B]`` heading (radians) from ``position`` to its :func:`waypoint` with ``clearance``: the
    x-axis of the route frame (``env.action=route_frame``, ``obs.route``)."""
    offset = (
        waypoint(field, grid, position, target, cell_size, clearance=clearance, moves=moves, current=current) - position
    )
    return torch.atan2(offset[:, 1], offset[:, 0])


def route_distance(field: torch.Tensor, position: torch.Tensor, target: torch.Tensor, cell_size: float) -> torch.Tensor:
    """``[B]`` metres from ``position`` to ``target`` along the shortest route, estimated from
    ``field`` (octile cells to the target's cell, ``[B, N, N]``): the least, over the 3×3 cells
    around the position, of the straight piece to a cell's centre plus that cell's distance (the
    target itself stands in for its cell's centre). Continuous across cell borders, unlike the
    field itself, so that a step's change in it is the step's progress along the route. The
    straight-line distance where no route is known (outside the map, or unreachable)."""
    n = field.shape[-1]
    window = window_around(field, position, 3, cell_size, outside=math.inf)  # [B, 3, 3]
    offsets = cell_offsets(3, -1, field.device)
    cell = torch.floor(position / cell_size)  # (j, i)
    centre_x = (cell[:, 0, None, None] + offsets[None, None, :] + 0.5) * cell_size
    centre_y = (cell[:, 1, None, None] + offsets[None, :, None] + 0.5) * cell_size
    centres = torch.stack(torch.broadcast_tensors(centre_x, centre_y), -1)  # [B, 3, 3, 2]
    centres = torch.where((window == 0)[..., None], target[:, None, None], centres)
    via = window * cell_size + (position[:, None, None] - centres).norm(dim=-1)
    best = via.flatten(1).amin(1)
    straight = (position - target).norm(dim=-1)
    inside = ((position >= 0) & (position < n * cell_size)).all(-1)
    return torch.where(inside & torch.isfinite(best), best, straight)


def flat_rows(tensors, batch_dims: int) -> list[torch.Tensor]:
    """``tensors`` with their ``batch_dims`` leading (batch) dims flattened into one: the route's
    functions take ``[B, ...]`` rows, an env's batch may have any shape."""
    return [t.reshape(-1, *t.shape[batch_dims:]) for t in tensors]
