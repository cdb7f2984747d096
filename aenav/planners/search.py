"""Heading tree search: the core that the predictive planner and the oracle share.

From each robot, try ``branching`` headings spread over the circle plus the heading straight at
the target, one step of the task's own rule each (:meth:`NavTask.move_robot`: out of map, exact
segment-versus-cell collision), against the cells that step must avoid; from every step that
survives, do it again, ``horizon`` steps deep, keeping the ``beam`` best nodes per robot by their
cost-to-go. The robot takes the first heading of the best branch: one that reaches the goal
soonest, else one that survives deepest and ends closest (by the cost-to-go) to the target.
What a step must avoid is the caller's: the true future grids (the oracle), or a bound on where
obstacles can be (the predictive planner). Batched over robots; no loop over robots or nodes.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import torch

from aenav.task import NavTask
from aenav.task.octile import cell_of

CostToGo = Callable[[torch.Tensor, torch.Tensor], torch.Tensor]
"""``cost(points [P, 2], rows [P]) -> [P]``: metres still to go from each point for robot ``rows[p]``.
It may carry ``cost.guide(points, rows) -> [P]``, one more heading to try from each node (down a
distance field: the way through a corridor that no fixed heading threads)."""
Penalty = Callable[[int, torch.Tensor, torch.Tensor], torch.Tensor]
"""``penalty(depth, points [P, 2], rows [P]) -> [P]``: added to the cost-to-go of the nodes that a
search reaches at ``depth`` (from 0), for robot ``rows[p]`` (a risk that ranks, not a rule that prunes)."""
UNREACHABLE = 1e3
"""Added to the straight-line distance where the distance field has no path (the target is walled
off): such robots still rank their steps, by plain distance."""


def check_search(**values: int) -> None:
    """``horizon``, ``branching`` and ``beam`` are positive integers (``branching`` ≥ 2)."""
    for name, value in values.items():
        minimum = 2 if name == "branching" else 1
        if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
            raise ValueError(f"{name} must be an integer ≥ {minimum}, got {value!r}")


@torch.no_grad()
def search_headings(
    task: NavTask,
    position: torch.Tensor,
    target: torch.Tensor,
    blocked: Sequence[torch.Tensor],
    cost_to_go: CostToGo,
    *,
    branching: int,
    beam: int,
    penalty: Penalty | None = None,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Headings ``[B]``, and how many steps deep the chosen branch survives ``[B]`` (0: none of the
    first steps does, and the heading points at the target; ``len(blocked) + 1``: it reaches the
    goal). ``blocked[d]`` ``[B, N, N]`` (float 0/1) holds the cells that the robot's step ``d + 1``
    must avoid; ``len(blocked)`` is the horizon. ``penalty`` (:data:`Penalty`) adds to the ranking of
    the nodes of each depth."""
    batch, device = position.shape[0], position.device
    goal_radius = task.config.goal_radius
    angles = torch.arange(branching, device=device) * (2 * math.pi / branching)
    guide = getattr(cost_to_go, "guide", None)
    k = branching + (2 if guide is not None else 1)
    offset = target - position
    best = torch.atan2(offset[:, 1], offset[:, 0])  # no first step survives: head for the target
    reached = torch.zeros(batch, dtype=torch.bool, device=device)
    survived = torch.zeros(batch, dtype=torch.long, device=device)
    nodes = position[:, None]  # [B, M, 2]
    first = torch.zeros(batch, 1, device=device)  # each node's first heading
    alive = torch.ones(batch, 1, dtype=torch.bool, device=device)
    for depth, grid in enumerate(blocked):
        alive = alive & ~reached[:, None]
        robot, node = alive.nonzero().unbind(1)
        if robot.numel() == 0:
            break
        here = nodes[robot, node]  # [A, 2]
        towards = target[robot] - here
        extra = [torch.atan2(towards[:, 1], towards[:, 0])[:, None]]
        if guide is not None:
            extra.append(guide(here, robot)[:, None])
        headings = torch.cat((angles.expand(len(robot), -1), *extra), 1)
        rows = robot.repeat_interleave(k)
        end, out, hit = task.move_robot(here.repeat_interleave(k, 0), headings.flatten(), grid, grid_index=rows)
        ok = ~out & ~hit
        firsts = headings.flatten() if depth == 0 else first[robot, node].repeat_interleave(k)
        at_goal = ok & ((end - target[rows]).norm(dim=-1) <= goal_radius)
        # Reaching the goal soonest wins outright (the first such branch found).
        new = at_goal & ~reached[rows]
        if new.any():
            hits = new.nonzero().squeeze(1).flip(0)  # writes in reverse, so the first found stays
            best[rows[hits]] = firsts[hits]
            reached[rows[hits]] = True
        to_go = cost_to_go(end, rows)
        if penalty is not None:
            to_go = to_go + penalty(depth, end, rows)
        cost = torch.where(ok & ~at_goal, to_go, math.inf)
        # Dense [B, M·K] views of this depth's nodes, for a per-robot choice and beam.
        width = nodes.shape[1] * k
        slot = (robot * width + node * k).repeat_interleave(k) + torch.arange(k, device=device).repeat(len(robot))
        dense_cost = torch.full((batch * width,), math.inf, device=device).index_put_((slot,), cost).view(batch, width)
        dense_end = torch.zeros(batch * width, 2, device=device).index_put_((slot,), end).view(batch, width, 2)
        dense_first = torch.zeros(batch * width, device=device).index_put_((slot,), firsts).view(batch, width)
        survives = torch.isfinite(dense_cost).any(1) & ~reached
        # A deeper survivor beats any shallower one; among survivors, the lowest cost-to-go.
        choice = dense_first.gather(1, dense_cost.argmin(1, keepdim=True))[:, 0]
        best = torch.where(survives, choice, best)
        survived = torch.where(survives, depth + 1, survived)
        keep = dense_cost.topk(min(beam, width), dim=1, largest=False)
        nodes = dense_end.gather(1, keep.indices[..., None].expand(-1, -1, 2))
        first = dense_first.gather(1, keep.indices)
        alive = torch.isfinite(keep.values)
    return best, torch.where(reached, len(blocked) + 1, survived)


def euclidean_cost(target: torch.Tensor) -> CostToGo:
    """Straight-line distance to the target: the cost-to-go where the map moves. Its guide is the
    heading straight at the target, so that every robot's search tries the same number of headings
    whatever its neighbours in the batch use (a robot's plan never depends on the others')."""

    def cost(points: torch.Tensor, rows: torch.Tensor) -> torch.Tensor:
        return (points - target[rows]).norm(dim=-1)

    def guide(points: torch.Tensor, rows: torch.Tensor) -> torch.Tensor:
        way = target[rows] - points
        return torch.atan2(way[:, 1], way[:, 0])

    cost.guide = guide  # type: ignore[attr-defined]
    return cost


def field_cost(field: torch.Tensor, grid: torch.Tensor, target: torch.Tensor, cell_size: float) -> CostToGo:
    """Cost-to-go from an octile distance field ``[B, N, N]`` (cells; :func:`distance_field`) on
    ``grid``: the best over the point's own cell and the neighbours one legal move away (free, no
    corner cutting: the field's own moves), each as its field value plus the straight piece from
    the point to its centre (to the target itself in the target's cell). A neighbour behind a
    wall corner does not count, so a point next to a wall is not valued by the far side of it."""
    n = field.shape[-1]
    flat = field.flatten(1) * cell_size
    free = (grid < 0.5).flatten(1)
    goal = cell_of(target, cell_size, n)
    offsets = torch.tensor([(di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1)], device=field.device)

    def candidates(points: torch.Tensor, rows: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Each of the 3×3 cells' value ``[P, 9]`` (inf where no legal move leads) and anchor ``[P, 9, 2]``."""
        own = torch.floor(points / cell_size).long().flip(-1).clamp(0, n - 1)  # (row, column)
        ij = own[:, None] + offsets  # [P, 9, 2]
        inside = ((ij >= 0) & (ij < n)).all(-1)
        cells = ij.clamp(0, n - 1)
        index = cells[..., 0] * n + cells[..., 1]
        side_a = cells[..., 0] * n + own[:, None, 1]  # (i + di, j)
        side_b = own[:, None, 0] * n + cells[..., 1]  # (i, j + dj)
        diagonal = (offsets != 0).all(-1)
        legal = inside & (~diagonal | (free[rows[:, None], side_a] & free[rows[:, None], side_b]))
        anchor = (cells.flip(-1).float() + 0.5) * cell_size
        anchor = torch.where((index == goal[rows, None])[..., None], target[rows, None], anchor)
        value = flat[rows[:, None], index] + (points[:, None] - anchor).norm(dim=-1)
        return torch.where(legal, value, math.inf), anchor

    def cost(points: torch.Tensor, rows: torch.Tensor) -> torch.Tensor:
        value = candidates(points, rows)[0].amin(1)
        straight = (points - target[rows]).norm(dim=-1)
        return torch.where(torch.isfinite(value), value, UNREACHABLE + straight)

    def guide(points: torch.Tensor, rows: torch.Tensor) -> torch.Tensor:
        """Towards the anchor that realises the cost: the next cell down the field."""
        value, anchor = candidates(points, rows)
        way = anchor.gather(1, value.argmin(1)[:, None, None].expand(-1, 1, 2))[:, 0] - points
        return torch.atan2(way[:, 1], way[:, 0])

    cost.guide = guide  # type: ignore[attr-defined]
    return cost
