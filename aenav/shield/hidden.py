"""Obstacles tracked into walls: where one that was seen going in can step out.

Where obstacles move over walls (:mod:`aenav.shield.walls`), a wall hides what is in it, and the
walls are no motion sources, so an obstacle that walks into one drops out of the tracked bound
and can step out of it next to the robot unforeseen (``sota_runs/navigation/levers/walls/ghosts.md``:
about half the collisions among walls). Obstacles keep their velocity, so one that was tracked
on its way in is known in there: its tracked box, moved on step by step, says where it can come out.
A hidden box is kept in map coordinates (per axis, the place in cells and the velocity in cells per
step). Each grid it is moved a step on and refined against what the grids say: now it is in a wall
(were it out of one, it would be seen, and tracked as any other), and in the older frames it was in
an occupied cell, as :func:`~aenav.shield.tracked.track` tests its boxes. A box none of whose
hypotheses is in a wall is dropped. Boxes enter from the tracks of the grid before the newest
(``prior``): those of a source out of the walls whose obstacle may now be in one. Where a box, moved on, reaches
an occupied cell out of the walls, the obstacle may be the one that stepped out there (:func:`hide`'s second
result): the tracker starts that source from the box (``GridHistory.emerge``), not from scratch, where the
wall's cells would let it have come out at any speed.

Not sound, by choice: only a source seen nowhere a step later goes in (one that may also have
walked on beside the wall is taken to have), only one whose velocity is known closely
(:data:`VELOCITY_WIDTH`), and a box is dropped once it is too wide to help (:data:`PLACE_WIDTH`),
may have reflected off the map's border, or has been in there :data:`LIFE` grids. An obstacle that was
in a wall before the walls were inferred, or that went in untracked (far from the robot), stays unseen.
The shield keeps clear of the hidden boxes only where it can (:class:`~aenav.shield.filter.SafetyShield`'s
``hidden``).
"""

from __future__ import annotations

import torch

from aenav.shield.tracked import _EPS, LEVELS, PRIOR_LEVELS, Tracks, _hull, _paint, _Past, _refine, summed
from aenav.task.config import check_int

VELOCITY_WIDTH = 0.5
"""Cells per step: a source's box goes into a wall only if its velocity is known that closely on both axes (two
velocity bins, :data:`~aenav.shield.binned.BINS`). One tracked from scratch beside a wall may have come out of it
at any speed: followed in, it would fan out over the whole wall and shut its doors again."""

PLACE_WIDTH = 2.0
"""Cells: a hidden box whose place grows wider on some axis (by its velocity's width each step) is dropped, where
it says too little to be worth keeping clear of; chosen on training-like episodes
(``sota_runs/navigation/levers/walls/hidden/choose.md``)."""

LIFE: int | None = 20
"""Grids a hidden box is kept after it went in (None: while it may hold its obstacle). A box whose velocity allows an
obstacle all but still in the wall stays consistent with every grid, and where it can step out stays shut (a door
beside it) long after its obstacle came out elsewhere. Not sound: a slow obstacle may still be in there. Chosen on
training-like episodes among 5, 10, 20 and None (``sota_runs/navigation/levers/walls/life/choose.md``; the
``hidden_life`` of :class:`~aenav.shield.history.GridHistory`)."""


class Hidden:
    """Boxes of obstacles that may be in a wall: per box its robot ``batch`` ``[G]`` and the box ``[G, 8]``
    (per axis, rows then columns: place low, high in cells of the map, velocity low, high in cells per step), and
    ``age`` ``[G]``: the grids it has been moved on since it went in (0: it went in at the newest; None: all 0)."""

    def __init__(self, batch: torch.Tensor, boxes: torch.Tensor, age: torch.Tensor | None = None) -> None:
        self.batch, self.boxes = batch, boxes
        self.age = torch.zeros_like(batch) if age is None else age

    def __len__(self) -> int:
        return len(self.batch)

    def bound(self, steps: tuple[int, ...], batch: int, n: int) -> tuple[torch.Tensor, ...]:
        """Per ``k`` of ``steps``, ``[B, N, N]`` bool: where the hidden obstacles may be ``k`` steps on."""
        anchor = torch.nn.functional.pad(self.batch[:, None], (0, 2))  # (robot, 0, 0): the boxes are in map cells
        return _paint(anchor, self.boxes, steps, batch, n)

    def rows(self, mask: torch.Tensor, *, renumber: bool = True) -> Hidden:
        """The boxes of the robots of ``mask`` ``[B]`` alone, numbered as ``x[mask]`` would be (or not)."""
        keep = mask[self.batch]
        batch = self.batch[keep]
        if renumber:
            batch = (mask.long().cumsum(0) - 1)[batch]
        return Hidden(batch, self.boxes[keep], self.age[keep])


def hide(hidden: Hidden | None, prior: Tracks | None, frames: list[torch.Tensor], walls: torch.Tensor,
         tables: list[torch.Tensor], levels: int = PRIOR_LEVELS, new_levels: int = LEVELS,
         life: int | None = LIFE) -> tuple[Hidden | None, Hidden | None]:  # fmt: skip
    """The hidden boxes at the newest of ``frames`` (``[B, N, N]`` each, oldest first; ``walls`` ``[B, N, N]``
    bool the cells taken for walls there; ``tables`` :func:`summed` of each frame but the newest): ``hidden``,
    those of the grid before, moved a step on, and the boxes of ``prior`` (the tracks made on the grid before)
    whose obstacle may have stepped into a wall, each refined ``levels`` times (module doc); None if none; with
    ``life``, none moved on ``life`` grids or more since it went in (:data:`LIFE`). And those of ``hidden`` moved on
    that may have stepped out of the walls (:func:`_stepped_out`; None if none)."""
    if life is not None:
        check_int("life", life, minimum=1)
    n = walls.shape[-1]
    parts, out = [], None
    if hidden is not None:
        moved, reflects = _moved(hidden.boxes, n)
        parts.append((hidden.batch, moved, reflects, hidden.age + 1))
        out = _stepped_out(hidden, moved, reflects, frames[-1] > 0.5, walls)
    if prior is not None and len(prior.boxes):
        parts.append(_gone_in(prior, frames[-1] > 0.5, walls))
    if not parts or not sum(len(p[0]) for p in parts):
        return None, out
    batch, boxes, reflects, age = (torch.cat(x) for x in zip(*parts, strict=True))
    keep = _touches(boxes, batch, walls) & ~reflects  # only a box with a wall's cell in reach can hold one
    if life is not None:
        keep &= age < life
    if not bool(keep.any()):
        return None, out
    batch, boxes, age = batch[keep], boxes[keep], age[keep]
    new = age == 0
    past = _Past(torch.stack([*tables, summed(walls)]), n, boxes.dtype)
    past.coef = past.coef + 1  # frame j back of the newest at j = 0 .. H − 1: the walls now, then the older frames
    here = torch.zeros(len(boxes), 2, 1, dtype=boxes.dtype, device=boxes.device)
    base = past.base(batch[:, None])
    need = torch.where(new, new_levels, levels)
    alive = torch.ones(len(boxes), dtype=torch.bool, device=boxes.device)
    for level in range(int(need.max())):
        active = (need > level).nonzero().squeeze(1)
        parent, children = _refine(boxes[active], level % 2, here[active], base[active], past, 1.0)
        has = torch.zeros(len(active), dtype=torch.bool, device=boxes.device)
        has[parent] = True
        alive[active] &= has
        boxes[active] = _hull(boxes[active], parent, children)
    box = boxes.view(-1, 2, 4)
    alive &= ((box[..., 1] - box[..., 0]) <= PLACE_WIDTH).all(1)
    if not bool(alive.any()):
        return None, out
    return Hidden(batch[alive], boxes[alive], age[alive]), out


def _stepped_out(hidden: Hidden, moved: torch.Tensor, reflects: torch.Tensor, now: torch.Tensor,
                 walls: torch.Tensor) -> Hidden | None:  # fmt: skip
    """Of the ``hidden`` boxes of the grid before the newest, moved a step on (boxes ``moved`` ``[G, 8]``, whether
    each may have reflected ``[G]``), those that may have stepped out of the walls (``[B, N, N]``
    bool) into a cell occupied ``now`` (``[B, N, N]`` bool): where an obstacle that went in is, if it is the one
    that came out there (None if none). Tracked from scratch, an obstacle that steps out of a wall may have come
    out at any speed (the wall's cells are occupied in every older frame); its carried box says which
    (:func:`~aenav.shield.binned.track_binned`'s ``emerged``)."""
    out = _touches(moved, hidden.batch, now & ~walls) & ~reflects
    return Hidden(hidden.batch[out], moved[out], hidden.age[out] + 1) if bool(out.any()) else None


def _gone_in(prior: Tracks, now: torch.Tensor, walls: torch.Tensor) -> tuple[torch.Tensor, ...]:
    """The boxes of ``prior`` that go into a wall, a step on (in map cells: robot ``[G]``, boxes ``[G, 8]``,
    whether each may have reflected ``[G]``, and their age ``[G]``, 0): those of a source out of the walls whose
    velocity is known closely (:data:`VELOCITY_WIDTH`) and that is seen nowhere a step later: none of its boxes moved a
    step on reaches a cell occupied ``now`` out of the walls (there, it is tracked as any other)."""
    cells = prior.cells[prior.source]
    boxes = prior.boxes.clone()
    boxes[:, [0, 1]] += cells[:, 1:2].to(boxes.dtype)
    boxes[:, [4, 5]] += cells[:, 2:3].to(boxes.dtype)
    moved, reflects = _moved(boxes, walls.shape[-1])
    seen = torch.zeros(len(prior.cells), dtype=torch.bool, device=boxes.device)
    seen[prior.source[_touches(moved, cells[:, 0], now & ~walls)]] = True
    out = ~walls[prior.cells[:, 0], prior.cells[:, 1], prior.cells[:, 2]]  # a source in a wall is the wall
    box = prior.boxes.view(-1, 2, 4)
    sharp = ((box[..., 3] - box[..., 2]) <= VELOCITY_WIDTH).all(1)
    gone = (out & ~seen)[prior.source] & sharp
    return cells[gone, 0], moved[gone], reflects[gone], torch.zeros_like(cells[gone, 0])


def _moved(boxes: torch.Tensor, n: int) -> tuple[torch.Tensor, torch.Tensor]:
    """The boxes a step on ``[G, 8]``, and which may have reflected off the map's border on the way ``[G]``."""
    box = boxes.view(-1, 2, 4).clone()
    box[..., 0] += box[..., 2] - _EPS
    box[..., 1] += box[..., 3] + _EPS
    return box.flatten(1), ((box[..., 0] <= 0) | (box[..., 1] >= n)).any(1)


def _touches(boxes: torch.Tensor, batch: torch.Tensor, cells: torch.Tensor) -> torch.Tensor:
    """``[G]`` bool: whether some cell of each box's place is one of ``cells`` ``[B, N, N]`` (four reads of a
    summed table)."""
    n = cells.shape[-1]
    side = n + 1
    flat = summed(cells).flatten()  # [B (N + 1)²]
    box = boxes.view(-1, 2, 4)
    first = (box[..., 0] - _EPS).floor().long().clamp(0, n - 1)  # [G, 2]
    last = (box[..., 1] + _EPS).floor().long().clamp(0, n - 1) + 1
    base = batch * side * side

    def at(r: torch.Tensor, c: torch.Tensor) -> torch.Tensor:
        return flat[base + r * side + c]

    total = at(last[:, 0], last[:, 1]) - at(first[:, 0], last[:, 1]) - at(last[:, 0], first[:, 1])
    return (total + at(first[:, 0], first[:, 1])) > 0
