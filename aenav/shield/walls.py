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
    the episodes that have a run of ``gate`` (:data:`EARLY_RUN`). Windows of bytes along the contiguous rows (the
    columns transposed), not pools of floats, which take many times as long for a batch of robots: the same cells."""
    if still.dtype != torch.bool:  # its bytes are read as such below
        raise TypeError(f"wall_cells: still must be a bool tensor, got {still.dtype}")
    n = still.shape[-1]
    ring = F.pad(still, (1, 1, 1, 1), value=True)  # the map's border counts as a wall's cell (a piece ending on it)
    both = torch.stack((ring, ring.mT)).view(torch.uint8)  # [2, B, N + 2, N + 2]: the columns as rows too
    walls = _runs(both, RUN)[..., 1:-1, 1:-1] & still
    if gate > RUN:  # an episode without so long a run has no walls yet
        walls &= (_runs(both, gate)[..., 1:-1, 1:-1] & still).flatten(1).any(1)[:, None, None]
    if JOINED is not None:  # a map with walls: its short pieces too
        threes = both[0].unfold(-2, 3, 1).sum(-1, dtype=torch.uint8)  # [B, N, N + 2]: each cell's column of three
        neighbours = threes[..., :n] + threes[..., 1 : n + 1] + threes[..., 2:] - still.view(torch.uint8)
        walls |= (neighbours >= JOINED) & still & walls.flatten(1).any(1)[:, None, None]
    for _ in range(GROW):
        walls = _grown(walls) & still
    return walls


def _runs(both: torch.Tensor, run: int) -> torch.Tensor:
    """``both`` ``[2, B, N + 2, N + 2]`` uint8 (the still cells with the border's ring occupied, and their transpose):
    True on the cells of every row or column run of ``run`` occupied cells."""
    start = both.unfold(-2, run, 1).amin(-1)  # a run's start: ``run`` still cells from there
    cover = F.pad(start, (0, 0, run - 1, run - 1)).unfold(-2, run, 1).amax(-1)  # then every cell of it
    return (cover[0] | cover[1].mT).bool()


def _grown(x: torch.Tensor) -> torch.Tensor:
    """``x`` ``[B, N, N]`` bool and its 8-neighbours."""
    n = x.shape[-1]
    rows = F.pad(x.view(torch.uint8), (1, 1, 1, 1)).unfold(-2, 3, 1).amax(-1)  # [B, N, N + 2]
    return (rows[..., :n] | rows[..., 1 : n + 1] | rows[..., 2:]).bool()
