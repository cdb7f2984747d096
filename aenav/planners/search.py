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

import functools
import math
from collections.abc import Callable, Sequence
from typing import NamedTuple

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
    angles = _angles(branching, device)
    guide = getattr(cost_to_go, "guide", None)
    k = branching + (2 if guide is not None else 1)
    offset = target - position
    best = torch.atan2(offset[:, 1], offset[:, 0])  # no first step survives: head for the target
    reached = torch.zeros(batch, dtype=torch.bool, device=device)
    survived = torch.zeros(batch, dtype=torch.long, device=device)
    # From depth 1: the beam's nodes [B, M, 2], each one's first heading [B, M], and which are real [B, M].
    nodes = first = alive = None
    for depth, grid in enumerate(blocked):
        if depth == 0:  # one node per robot, none at the goal yet: the robots themselves
            robot, here = torch.arange(batch, device=device), position
            extra = [best[:, None]]  # straight at the target
        else:
            alive = alive & ~reached[:, None]
            robot, node = alive.nonzero().unbind(1)
            here = nodes[robot, node]  # [A, 2]
            towards = target[robot] - here
            extra = [torch.atan2(towards[:, 1], towards[:, 0])[:, None]]
        if robot.numel() == 0:
            break
        if guide is not None:
            extra.append(guide(here, robot)[:, None])
        headings = torch.cat((angles.expand(len(robot), -1), *extra), 1)
        rows = robot.repeat_interleave(k)
        end, out, hit = task.move_robot(here.repeat_interleave(k, 0), headings.flatten(), grid, grid_index=rows)
        ok = ~out & ~hit
        firsts = headings.flatten() if depth == 0 else first[robot, node].repeat_interleave(k)
        at_goal = ok & (torch.linalg.vector_norm(end - target[rows], dim=-1) <= goal_radius)
        # Reaching the goal soonest wins outright (the first such branch found).
        new = at_goal if depth == 0 else at_goal & ~reached[rows]
        if new.any():
            hits = new.nonzero().squeeze(1).flip(0)  # writes in reverse, so the first found stays
            best[rows[hits]] = firsts[hits]
            reached[rows[hits]] = True
        to_go = cost_to_go(end, rows)
        if penalty is not None:
            to_go = to_go + penalty(depth, end, rows)
        cost = torch.where(ok & ~at_goal, to_go, math.inf)
        # Dense [B, M·K] views of this depth's nodes, for a per-robot choice and beam (at depth 0, every
        # robot's K nodes in order: the nodes themselves).
        if depth == 0:
            width = k
            dense_cost, dense_end, dense_first = cost.view(batch, k), end.view(batch, k, 2), firsts.view(batch, k)
        else:
            width = nodes.shape[1] * k
            slot = (robot * width + node * k).repeat_interleave(k) + torch.arange(k, device=device).repeat(len(robot))
            dense_cost = torch.full((batch * width,), math.inf, device=device).index_put_((slot,), cost)
            dense_cost = dense_cost.view(batch, width)
            dense_end = torch.zeros(batch * width, 2, device=device).index_put_((slot,), end).view(batch, width, 2)
            dense_first = torch.zeros(batch * width, device=device).index_put_((slot,), firsts).view(batch, width)
        survives = torch.isfinite(dense_cost).any(1) & ~reached
        # A deeper survivor beats any shallower one; among survivors, the lowest cost-to-go.
        choice = dense_first.gather(1, dense_cost.argmin(1, keepdim=True))[:, 0]
        best = torch.where(survives, choice, best)
        survived = torch.where(survives, depth + 1, survived)
        if depth == len(blocked) - 1:  # no deeper step to keep nodes for
            break
        keep = dense_cost.topk(min(beam, width), dim=1, largest=False)
        nodes = dense_end.gather(1, keep.indices[..., None].expand(-1, -1, 2))
        first = dense_first.gather(1, keep.indices)
        alive = torch.isfinite(keep.values)
    return best, torch.where(reached, len(blocked) + 1, survived)


@functools.lru_cache(maxsize=16)
def _angles(branching: int, device: torch.device) -> torch.Tensor:
    """``branching`` headings spread over the circle, made once per count and device (never written to)."""
    with torch.inference_mode(False):
        return torch.arange(branching, device=device) * (2 * math.pi / branching)


def euclidean_cost(target: torch.Tensor) -> CostToGo:
    """Straight-line distance to the target: the cost-to-go where the map moves. Its guide is the
    heading straight at the target, so that every robot's search tries the same number of headings
    whatever its neighbours in the batch use (a robot's plan never depends on the others')."""

    def cost(points: torch.Tensor, rows: torch.Tensor) -> torch.Tensor:
        return torch.linalg.vector_norm(points - target[rows], dim=-1)

    def guide(points: torch.Tensor, rows: torch.Tensor) -> torch.Tensor:
        way = target[rows] - points
        return torch.atan2(way[:, 1], way[:, 0])

    cost.guide = guide  # type: ignore[attr-defined]
    return cost


def per_row_cost(use: torch.Tensor, chosen: CostToGo, otherwise: CostToGo) -> CostToGo:
    """``chosen`` (and its guide) for the robots of ``use`` (``[B]`` bool), ``otherwise`` for the rest: each
    robot's cost-to-go its own, whichever its neighbours in the batch take."""

    def either(points: torch.Tensor, rows: torch.Tensor, of_chosen, of_otherwise) -> torch.Tensor:
        out = of_otherwise(points, rows)
        pick = use[rows].nonzero().squeeze(1)
        if pick.numel():
            out[pick] = of_chosen(points[pick], rows[pick])
        return out

    def cost(points: torch.Tensor, rows: torch.Tensor) -> torch.Tensor:
        return either(points, rows, chosen, otherwise)

    def guide(points: torch.Tensor, rows: torch.Tensor) -> torch.Tensor:
        return either(points, rows, chosen.guide, otherwise.guide)  # type: ignore[attr-defined]

    cost.guide = guide  # type: ignore[attr-defined]
    return cost


NEIGHBOURS = tuple((di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1))
"""The 3×3 moves (row, column offsets) that :func:`field_cost` weighs, in the order its ties break."""


class _Neighbourhood(NamedTuple):
    """Per cell (flat i·N + j) and neighbour, ``[N·N, 9]``: the neighbour's flat index (clamped to the map),
    the cells a diagonal move passes ((i + di, j), (i, j + dj)), whether the neighbour is on the map, the
    neighbour's centre ``[N·N, 9, (x, y)]`` (metres); whether each neighbour is a diagonal ``[9]``."""

    index: torch.Tensor
    side_a: torch.Tensor
    side_b: torch.Tensor
    inside: torch.Tensor
    centre: torch.Tensor
    diagonal: torch.Tensor


@functools.lru_cache(maxsize=16)
def _neighbourhood(n: int, cell_size: float, device: torch.device) -> _Neighbourhood:
    with torch.inference_mode(False), torch.no_grad():  # plain tensors, whatever mode first asks for them
        i, j = torch.meshgrid(torch.arange(n, device=device), torch.arange(n, device=device), indexing="ij")
        own = torch.stack((i, j), -1).reshape(-1, 1, 2)
        offsets = torch.tensor(NEIGHBOURS, device=device)
        ij = own + offsets  # [N·N, 9, 2]
        cells = ij.clamp(0, n - 1)
        return _Neighbourhood(
            index=cells[..., 0] * n + cells[..., 1],
            side_a=cells[..., 0] * n + own[..., 1],
            side_b=own[..., 0] * n + cells[..., 1],
            inside=((ij >= 0) & (ij < n)).all(-1),
            centre=(cells.flip(-1).float() + 0.5) * cell_size,
            diagonal=(offsets != 0).all(-1),
        )


def field_moves(field: torch.Tensor, grid: torch.Tensor, cell_size: float) -> torch.Tensor:
    """``[B, N·N, 9]``: from each cell of ``grid``, the octile field ``[B, N, N]`` (cells) of each of the
    :data:`NEIGHBOURS` one legal move away, in metres: the field's own moves (the cell itself, the four
    sides, a diagonal only past two free corners: no corner cutting), inf off the map or where no legal move
    leads. What :func:`field_cost` reads per point: built once per grid and target, so that a search's
    cost-to-go is a few lookups per node (:class:`~aenav.planners.astar.FieldCache` keeps it)."""
    near = _neighbourhood(field.shape[-1], cell_size, field.device)
    free = (grid < 0.5).flatten(1)
    legal = near.inside & (~near.diagonal | (free[:, near.side_a] & free[:, near.side_b]))
    return torch.where(legal, (field.flatten(1) * cell_size)[:, near.index], math.inf)


def field_cost(moves: torch.Tensor, target: torch.Tensor, cell_size: float,
               goal: torch.Tensor | None = None) -> CostToGo:  # fmt: skip
    """Cost-to-go from an octile distance field, through its legal moves ``moves`` (:func:`field_moves`):
    the best over the point's own cell and the neighbours one legal move away, each as its field value plus
    the straight piece from the point to its centre (to the target itself in the target's cell, ``goal``:
    the flat index of each target's cell, computed here if not given). A neighbour behind a wall corner does
    not count, so a point next to a wall is not valued by the far side of it."""
    n = math.isqrt(moves.shape[1])
    goal = cell_of(target, cell_size, n) if goal is None else goal
    near = _neighbourhood(n, cell_size, moves.device)
    index, centre = near.index, near.centre

    def candidates(points: torch.Tensor, rows: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Each of the 3×3 cells' value ``[P, 9]`` (inf where no legal move leads) and anchor ``[P, 9, 2]``."""
        own = cell_of(points, cell_size, n)
        anchor = torch.where((index[own] == goal[rows, None])[..., None], target[rows, None], centre[own])
        return moves[rows, own] + torch.linalg.vector_norm(points[:, None] - anchor, dim=-1), anchor

    def cost(points: torch.Tensor, rows: torch.Tensor) -> torch.Tensor:
        value = candidates(points, rows)[0].amin(1)
        straight = torch.linalg.vector_norm(points - target[rows], dim=-1)
        return torch.where(torch.isfinite(value), value, UNREACHABLE + straight)

    def guide(points: torch.Tensor, rows: torch.Tensor) -> torch.Tensor:
        """Towards the anchor that realises the cost: the next cell down the field."""
        value, anchor = candidates(points, rows)
        way = anchor.gather(1, value.argmin(1)[:, None, None].expand(-1, 1, 2))[:, 0] - points
        return torch.atan2(way[:, 1], way[:, 0])

    cost.guide = guide  # type: ignore[attr-defined]
    return cost
