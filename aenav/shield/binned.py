"""The tracked bound with a source's hypotheses kept per velocity bin, carried box by box.

:mod:`aenav.shield.tracked` keeps one box per source, the hull of its kept hypotheses. What the
frames allow is a thin diagonal in (place, velocity): a fast obstacle's place and speed trade off
against each other. Its hull spans the whole cell and a wide range of speeds (levers/information/),
and the hull, not the diagonal, is what is carried to the next grid, so the frames beyond the history
add little. Here a source keeps one box per velocity bin (``bins`` per cell per step and axis: the
hull of its kept hypotheses whose velocity lies in that bin), and each box is carried to the next grid
on its own: moved a step on and cut into the cells it reaches. A source of the new grid starts from
the pieces that reach its cell, refined ``prior_levels`` times, so the diagonal is kept, and it narrows
grid by grid, down to the bins' width. A source from scratch keeps one hull until its last level, as
:func:`~aenav.shield.tracked.track` does: the carried pieces are what the bins are for, and binning its
eight levels as well cost two to three times the time for no success measured (``levers/shield_bins/``
against ``tracked_bins/``). Sound for
the same reasons as :func:`~aenav.shield.tracked.track`: every piece holds every obstacle its box held,
moved one step on; the cells a source may have been fed from untracked, or through a reflection, start
afresh (``tests/shield/``).
"""

from __future__ import annotations

from collections.abc import Sequence

import torch

from aenav.shield.hidden import Hidden
from aenav.shield.tracked import (
    _EPS,
    _FACES,
    LEVELS,
    PRIOR_LEVELS,
    Tracks,
    _first_boxes,
    _hull,
    _neighbours,
    _Past,
    _refine,
    _unwalled,
    check_track,
)
from aenav.task.config import check_int

BINS = 8
"""Velocity bins per cell per step and axis of :class:`~aenav.planners.TrackedPlanner`'s and
:class:`~aenav.shield.SafetyShield`'s bound by default (``levers/tracked_bins/``, ``shield_bins/``; 8: a
quarter of a cell per step wide at the task's speed limit)."""


class BinnedTracks(Tracks):
    """:class:`Tracks` whose hypotheses are boxes per source and velocity bin: :attr:`hull` ``[U, 8]``
    holds them, :attr:`unit` ``[U]`` their sources; the bound is painted from them."""

    def __init__(self, cells: torch.Tensor, unit: torch.Tensor, boxes: torch.Tensor, batch: int, n: int,
                 carried: torch.Tensor, bins: int) -> None:  # fmt: skip
        super().__init__(cells, boxes, unit, boxes, batch, n, carried)
        self.unit, self.bins = unit, bins

    def same_as(self, other: Tracks) -> bool:
        return isinstance(other, BinnedTracks) and self.bins == other.bins and super().same_as(other)

    def rows(self, mask: torch.Tensor, *, renumber: bool = True) -> BinnedTracks:
        keep, cells, batch, number = self._kept_cells(mask, renumber)
        kept = keep[self.unit]
        return BinnedTracks(cells, number[self.unit[kept]], self.hull[kept], batch, self.n, self.carried[keep],
                            self.bins)  # fmt: skip


def track_binned(frames: Sequence[torch.Tensor], *, sources: torch.Tensor | None = None, speed: float = 1.0,
                 levels: int = LEVELS, prior: Tracks | None = None, prior_levels: int = PRIOR_LEVELS,
                 tables: Sequence[torch.Tensor] | None = None, bins: int = BINS,
                 walls: torch.Tensor | None = None, emerged: Hidden | None = None) -> BinnedTracks:  # fmt: skip
    """:func:`~aenav.shield.tracked.track`, a source's hypotheses kept per velocity bin (module doc).
    A ``prior`` that is not :class:`BinnedTracks` of the same ``bins`` is not carried. ``emerged``: boxes (in map
    cells, a step on) of obstacles that may have stepped out of a wall (:func:`~aenav.shield.hidden.hide`'s second
    result), carried as the prior's are, into the sources they reach: a source out of a wall starts from where the
    obstacle followed in there is, not from scratch (not sound: another obstacle may have been in the wall
    unseen, as :mod:`~aenav.shield.hidden` says)."""
    check_track(frames, speed, levels, prior_levels, prior, tables)
    check_int("bins", bins, minimum=1)
    grids = torch.stack([f > 0.5 for f in frames])  # [H, B, N, N]
    now = grids[-1]
    batch, n, device = now.shape[0], now.shape[-1], now.device
    cells = (now if sources is None else now & sources).nonzero()  # [M, 3]: batch, row, column
    m = cells.shape[0]
    unit, boxes = torch.arange(m, device=device), _first_boxes(m, speed, device)
    warm = torch.zeros(m, dtype=torch.bool, device=device)
    if grids.shape[0] == 1:
        return BinnedTracks(cells, unit, boxes, batch, n, warm, bins)
    cold = unit
    if isinstance(prior, BinnedTracks) and prior.bins == bins:
        warm, piece_unit, pieces = _carried_pieces(cells, _unwalled(grids[-2], walls), prior, n, emerged)
        cold = (~warm).nonzero().squeeze(1)
        unit, boxes = _merge(torch.cat([piece_unit, cold]), torch.cat([pieces, boxes[cold]]), bins, speed)
    past = _Past.of(grids, tables, boxes.dtype)
    here, base = cells[:, 1:, None].to(boxes.dtype), past.base(cells)  # per source, once for every level
    need = torch.where(warm, prior_levels, levels)
    # Below ``everyone`` every source is refined; at ``alone``, the sources from scratch alone, in one go.
    everyone = min(levels, prior_levels) if len(cold) < m else levels
    alone = _alone_levels(len(cold), m, levels, prior_levels)
    for level in range(int(need.max()) if m else 0):
        if level in alone:
            if level == alone.start:
                boxes = _refine_alone(unit, boxes, warm, alone, here, base, past, speed)
            continue
        unit, boxes = _level(unit, boxes, level, level < everyone, warm, need, here, base, past, speed, levels, bins)
    return BinnedTracks(cells, unit, boxes, batch, n, warm, bins)


def _alone_levels(cold: int, sources: int, levels: int, prior_levels: int) -> range:
    """The levels at which the ``cold`` sources from scratch (of ``sources``) are refined alone, one hull each,
    but their last (:func:`_refine_alone`): from the first that no carried source is refined at."""
    return range(prior_levels if cold < sources else 0, levels - 1) if cold else range(0)


def _level(unit: torch.Tensor, boxes: torch.Tensor, level: int, everyone: bool, warm: torch.Tensor,
           need: torch.Tensor, here: torch.Tensor, base: torch.Tensor, past: _Past, speed: float, levels: int,
           bins: int) -> tuple[torch.Tensor, torch.Tensor]:  # fmt: skip
    """One refinement of the boxes of the sources that ``need`` more than ``level`` (``everyone``: all do),
    then one box per source and velocity bin (one per source from scratch, but at its last level)."""
    active = None if everyone else need[unit] > level
    source, box = (unit, boxes) if everyone else (unit[active], boxes[active])
    parent, children = _refine(box, level % 2, here[source], base[source], past, speed)
    kept = source[parent]
    # A source none of whose children passes (float slack alone decides that) keeps its boxes.
    has = torch.zeros(len(warm), dtype=torch.bool, device=warm.device)
    has[kept] = True
    lost = ~has[source]
    rest = [] if everyone else [unit[~active]]
    unit = torch.cat([kept, source[lost], *rest])
    one = ~warm[unit] & (level + 1 < levels)  # a source from scratch: one hull but at its last level
    rest = [] if everyone else [boxes[~active]]
    return _merge(unit, torch.cat([children, box[lost], *rest]), bins, speed, one)


def _refine_alone(unit: torch.Tensor, boxes: torch.Tensor, warm: torch.Tensor, levels: range, here: torch.Tensor,
                  base: torch.Tensor, past: _Past, speed: float) -> torch.Tensor:  # fmt: skip
    """``boxes`` with each source from scratch (one box each) refined at ``levels`` and kept as the hull of
    its children: what :func:`_level` makes of them there, where no carried source is refined. A carried
    source's boxes stay as they are: one per velocity bin already, :func:`_merge` would give them back
    unchanged (a hull's middle velocity lies in its boxes' bin, to the float, per axis)."""
    scratch = ~warm[unit]
    box, source = boxes[scratch], unit[scratch]
    here, base = here[source], base[source]
    for level in levels:
        parent, children = _refine(box, level % 2, here, base, past, speed)
        box = _hull(box, parent, children)
    return boxes.index_put((scratch,), box)


def _merge(unit: torch.Tensor, boxes: torch.Tensor, bins: int, speed: float, one: torch.Tensor | None = None
           ) -> tuple[torch.Tensor, torch.Tensor]:  # fmt: skip
    """One box per source and velocity bin (of each box's middle velocity, per axis): the hull of its boxes;
    the sources of the boxes ``one`` ``[K]`` marks, one box (the hull of all of theirs)."""
    middle = (boxes[:, [2, 6]] + boxes[:, [3, 7]]) / 2  # [K, 2] velocities, rows and columns
    bin_ = ((middle / speed + 1) * (bins / 2)).floor().long().clamp(0, bins - 1)
    if one is not None:
        bin_ = bin_.masked_fill(one[:, None], 0)
    key = (unit * bins + bin_[:, 0]) * bins + bin_[:, 1]
    keys, which = torch.unique(key, return_inverse=True)
    sign = _FACES.to(boxes.device, boxes.dtype)  # one amin takes every face, the high ones negated
    far = torch.full((len(keys), 8), torch.inf, device=boxes.device, dtype=boxes.dtype)
    hull = far.scatter_reduce(0, which[:, None].expand(-1, 8), boxes * sign, "amin").mul_(sign)
    return keys // (bins * bins), hull


_REACH = torch.tensor([[dr, dc] for dr in range(3) for dc in range(3)])
"""The cells a moved box can reach, from the cell of its lowest corner (it is under two cells wide)."""

_REACH_HIDDEN = torch.tensor([[dr, dc] for dr in range(4) for dc in range(4)])
"""The cells an emerged box can reach, from the cell of its lowest corner (it is under three cells wide: at most
:data:`~aenav.shield.hidden.PLACE_WIDTH`, plus a step at :data:`~aenav.shield.hidden.VELOCITY_WIDTH`)."""


def _carried_pieces(cells: torch.Tensor, before: torch.Tensor, prior: BinnedTracks, n: int,
                    emerged: Hidden | None = None) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:  # fmt: skip
    """Whether each source may start from the carried boxes ``[M]`` (every occupied cell around it in
    the grid ``before`` was a source of ``prior``, none of whose boxes may have reflected since, and some
    box, or some box of ``emerged``, reaches it), and the pieces for those that may: each box of ``prior``
    moved a step on (and each of ``emerged``) cut into the cells it reaches, as their sources ``[P]`` and
    boxes ``[P, 8]``."""
    _, index, known, unknown = _neighbours(cells, before, prior, n)
    box = prior.hull.view(-1, 2, 4)  # [U, axis, (place lo, hi, velocity lo, hi)]
    here = prior.cells[prior.unit, 1:].to(box.dtype)  # [U, 2]
    lo = here + box[..., 0] + box[..., 2] - _EPS  # where the box puts its obstacle now, had it not reflected
    hi = here + box[..., 1] + box[..., 3] + _EPS
    reflects = torch.zeros(len(prior.cells) + 1, dtype=torch.bool, device=cells.device)  # a last one for index −1
    reflects[prior.unit[((lo <= 0) | (hi >= n)).any(1)]] = True
    reflected = (known & reflects[index]).any(1)
    spot = torch.full((before.numel(),), -1, dtype=torch.long, device=cells.device)
    spot[(cells[:, 0] * n + cells[:, 1]) * n + cells[:, 2]] = torch.arange(len(cells), device=cells.device)
    parts = [_cut(box, lo, hi, prior.cells[prior.unit, 0], spot, n, _REACH)]
    if emerged is not None and len(emerged):  # in map cells already, a step on
        ebox = emerged.boxes.view(-1, 2, 4)
        parts.append(_cut(ebox, ebox[..., 0] - _EPS, ebox[..., 1] + _EPS, emerged.batch, spot, n, _REACH_HIDDEN))
    source, pieces = (torch.cat(x) for x in zip(*parts, strict=True))
    reaches = torch.zeros(len(cells), dtype=torch.bool, device=cells.device)
    reaches[source] = True
    warm = ~unknown & ~reflected & reaches
    use = warm[source]
    return warm, source[use], pieces[use]


def _cut(box: torch.Tensor, lo: torch.Tensor, hi: torch.Tensor, batch: torch.Tensor, spot: torch.Tensor, n: int,
         reach: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:  # fmt: skip
    """Boxes ``[U, 2, 4]`` whose obstacles are now within ``lo``..``hi`` ``[U, 2]`` (map cells), cut into the
    sources' cells they reach (``spot``: each map cell's source, −1 for none; ``reach`` the cells from the lowest
    corner's): the pieces' sources ``[P]`` and boxes ``[P, 8]``, places in their cells."""
    at = lo.floor().long()[:, None] + reach.to(box.device)  # [U, R, 2]
    reached = (at <= hi.floor().long()[:, None]).all(-1) & ((at >= 0) & (at < n)).all(-1)
    source = spot[(batch[:, None] * n + at[..., 0].clamp(0, n - 1)) * n + at[..., 1].clamp(0, n - 1)]  # [U, R]
    reached &= source >= 0
    which, slot = reached.nonzero().unbind(1)
    pieces = box[which].clone()
    corner = at[which, slot].to(box.dtype)
    pieces[..., 0] = (lo[which] - corner).clamp(0, 1)
    pieces[..., 1] = (hi[which] - corner).clamp(0, 1)
    return source[which, slot], pieces.flatten(1)
