"""Which occupied cells a planner that sees only grids takes for walls where obstacles move.

From grids alone a line of occupied cells is also a file of obstacles sliding along it: every
cell behind each of them is occupied in every frame, so the trackers' sound hypotheses
(:mod:`aenav.shield.tracked`) let a wall's end slide into the door beside it, and every door and
corridor stays shut while obstacles move (generated rooms and mazes under moving obstacles:
``sota_runs/navigation/levers/walls/``). A planner that knows its map takes the walls as
static; one that sees only grids infers them. A wall here is a cell occupied in every grid of the
episode so far, at least ``after`` of them, in a straight run of at least :data:`RUN` such cells
along a row or a column, or joined to one through at most :data:`GROW` more such cells (a wall's
short pieces between a door and a junction). A scattered obstacle standing still is one such cell,
and four in a line are rare on the paper's maps. Where an episode has such a run, it is a map with
walls, and a still piece of three or more cells (:data:`JOINED`) is a wall too: a wall's pieces between
two doors are often shorter than a run, and read as a file of obstacles they shut both doors.

Walls are taken as occupied at every step ahead and are no motion sources, nor feeders of the sources
beside them (a source there may start from the carried hulls, :func:`~aenav.shield.tracked.track`'s
``walls``). That is unsound where an obstacle hides in one (on generated maps obstacles pass through
walls) or where obstacles that stood still in a line move off: the price of doors that open. An
obstacle tracked on its way into a wall is followed in there (:mod:`aenav.shield.hidden`), so where it
can step out is known; one that was in a wall before the walls were inferred steps out unforeseen.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

RUN = 4
"""Cells in a straight run of still cells that make a wall (the cell beyond the map's border counts as one)."""

GROW = 2
"""Steps (8-neighbours, through still cells) by which a wall takes in the still cells joined to it."""

JOINED: int | None = 2
"""Still 8-neighbours (the map's border counts) that make a still cell a wall, where the episode has a run of
:data:`RUN`: every piece of three or more cells has one with two (a chain's middle), and :data:`GROW` takes in
the rest. Lone still cells and pairs off the border stay obstacles. None: runs alone (a lever may change it:
``sota_runs/navigation/levers/walls/pieces/``)."""

EARLY_RUN: int | None = 8
"""A run of still cells this long makes an episode a map with walls from :data:`EARLY_AFTER` grids on, before
:data:`WALL_AFTER` (where a run of :data:`RUN` does): the walls then come at once (its pieces, :data:`JOINED`), and
eight obstacles standing still in a line are rarer than four (None: not before :data:`WALL_AFTER`;
``sota_runs/navigation/levers/walls/early/``)."""

EARLY_AFTER = 4
"""Grids of an episode after which a run of :data:`EARLY_RUN` still cells is taken for a wall."""

WALL_AFTER = 12
"""Grids of an episode after which the tracked planners and the shield take its still runs for walls
(``walls=``). Chosen on training-like scatter maps (env seeds 7-11, 1,000 episodes each, every grid of 200
steps): after 8 grids, runs of obstacles that stood still were taken for walls in 35 of 5,000 episodes at
0.1 m/s and 1 at 0.25; after 12, in 8 at 0.1 m/s and none at 0.25 or 0.5
(``sota_runs/navigation/levers/walls/false_walls.md``)."""


def wall_cells(still: torch.Tensor, gate: int = RUN) -> torch.Tensor:
    """``[B, N, N]`` bool: the cells of ``still`` (occupied in every grid so far, ``[B, N, N]`` bool) that
    lie in a row or column run of :data:`RUN` of them, or (in the episodes with such a run) have :data:`JOINED`
    still neighbours, grown by :data:`GROW` steps within ``still``; with ``gate`` longer than :data:`RUN`, only in
    the episodes that have a run of ``gate`` (:data:`EARLY_RUN`)."""
    x = still[:, None].float()  # [B, 1, N, N]
    ring = F.pad(x, (1, 1, 1, 1), value=1.0)  # the map's border counts as a wall's cell (a piece ending on it)
    walls = _runs(ring, RUN)[..., 1:-1, 1:-1] * x
    if gate > RUN:  # an episode without so long a run has no walls yet
        walls = walls * _runs(ring, gate)[..., 1:-1, 1:-1].mul(x).flatten(1).amax(1)[:, None, None, None]
    if JOINED is not None:  # a map with walls: its short pieces too
        neighbours = F.avg_pool2d(ring, 3, stride=1) * 9 - x  # [B, 1, N, N]: still 8-neighbours, the border's too
        pieces = (neighbours > JOINED - 0.5) * x * walls.flatten(1).amax(1)[:, None, None, None]
        walls = walls.maximum(pieces)
    for _ in range(GROW):
        walls = F.max_pool2d(walls, 3, stride=1, padding=1) * x
    return walls[:, 0] > 0.5


def _runs(ring: torch.Tensor, run: int) -> torch.Tensor:
    """``ring`` ``[B, 1, N + 2, N + 2]`` (the still cells, the border's ring occupied): 1 on the cells of every row or
    column run of ``run`` occupied cells."""
    out = torch.zeros_like(ring)
    for kernel in ((1, run), (run, 1)):
        # a run's start: ``run`` still cells from there (a min over the window), then every cell of it
        start = -F.max_pool2d(-ring, kernel, stride=1)
        pad = (run - 1, run - 1, 0, 0) if kernel[0] == 1 else (0, 0, run - 1, run - 1)
        out = out.maximum(F.max_pool2d(F.pad(start, pad), kernel, stride=1))
    return out
