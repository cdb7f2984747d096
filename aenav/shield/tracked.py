"""Where moving obstacles can be k steps ahead, from a longer run of grids: motion hypotheses tested
against every frame.

:func:`~aenav.shield.reachable.reachable` reads three grids, so a fast obstacle's bound still grows
by up to a cell per step ahead. A longer history pins each obstacle's speed and its place in its cell
down much further. Each occupied cell of the newest grid is a source. A hypothesis for it is a box, per
axis (in cells and cells per step): where in the cell the obstacle is now, and its velocity. A box is
kept only if, for every older frame j steps back, the cells that the box puts the obstacle in
(``now − v·j``) hold an occupied cell there, and its slowest velocity is within the speed limit. That
is a necessary condition for a real obstacle whose state lies in the box, so the kept boxes cover
every obstacle. Each source keeps one box, the hull of its kept ones; a level cuts the hull's place and
velocity along one axis in quarters (rows and columns in turn), tests the 16 children, and takes the
hull of those kept. So the work is 16 boxes per source and level, however ambiguous the frames. The
union of where the last level's kept boxes put their obstacle k steps ahead is the bound.

Carried hulls (:func:`track`'s ``prior``). An obstacle's state a step later is its state moved by its
velocity, so the hulls of the last grid's sources, moved a step on, cover every obstacle that they
covered; a source of the new grid starts from the hull of those that reach its cell, and a couple of
refinements against the history narrow it again. It thus remembers what frames beyond the history
said, at a quarter of the refinements.

Reflections. An obstacle reflects when its centre would leave the map. Going back, the first
reflection puts the unreflected position on or beyond the border (its mirror), so a box is tested
only while its unreflected positions stay inside the map; after that, older frames say nothing
about it. Reflections ahead are unfolded, as in :mod:`aenav.shield.reachable`. Frames that are all
occupied (a history too short, or an episode restarted) allow every box, so the bound is sound from
the first grid on. It is sound against the task's own dynamics (``tests/shield/test_tracked.py``).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import torch

from aenav.task.config import check_int

_EPS = 1e-4
"""Cells of slack on every range, for the simulator's float32 positions."""

_INSET = 2e-4
"""How far the first box's faces sit inside the cell and the speed limit. A face is where the slack
would add a whole cell for states that cannot reach it (an obstacle just on its cell's far edge, at
exactly the speed limit): inset by more than the slack, a range ends short of that cell. An
obstacle then escapes the bound only if it is within the inset of two faces at once (its cell's
edge and the velocity's limit), a chance of about 1e-7 per obstacle and step."""

LEVELS = 8
"""Refinements of the hypothesis boxes, rows and columns in turn (four each: a set much smaller than
its first box ends up 4⁻⁴ of it wide)."""


PRIOR_LEVELS = 2
"""Refinements of a box that the last call's hull carried forward (:class:`Tracks`): one per axis. The
carried box already holds what every frame seen so far says, older ones beyond the history included,
so a quarter cut per axis against the history keeps it as narrow as the full refinement from scratch."""


def tracked(
    frames: Sequence[torch.Tensor],
    steps: tuple[int, ...],
    *,
    sources: torch.Tensor | None = None,
    speed: float = 1.0,
    levels: int = LEVELS,
) -> tuple[torch.Tensor, ...]:
    """Per ``k`` of ``steps``, ``[B, N, N]`` bool: the cells that an obstacle may occupy ``k`` steps
    after the newest of ``frames`` (whole grids ``[B, N, N]``, oldest first, any number). ``sources``
    ``[B, N, N]`` bool limits the bound to obstacles now in those cells (the rest are left out: a
    planner passes the cells near its robot); ``speed`` is the largest obstacle speed in cells per step
    (v_max·dt / cell size, 1 at the task's defaults)."""
    _check_steps(steps)
    return track(frames, sources=sources, speed=speed, levels=levels).bound(steps)


class Tracks:
    """What :func:`track` made of the obstacles in the newest grid: per source cell the boxes kept at
    its last refinement (for the bound) and their hull (carried to the next grid: ``prior``)."""

    def __init__(self, cells: torch.Tensor, hull: torch.Tensor, source: torch.Tensor, boxes: torch.Tensor,
                 batch: int, n: int, carried: torch.Tensor | None = None) -> None:  # fmt: skip
        self.cells, self.hull = cells, hull
        """``[M, 3]`` (batch, row, column) and ``[M, 8]``: the sources and their hulls."""
        self.carried = torch.zeros(len(cells), dtype=torch.bool, device=cells.device) if carried is None else carried
        """``[M]`` bool: the sources that started from a carried hull (``prior``), not from scratch."""
        self.source, self.boxes = source, boxes
        """``[K]`` (index into :attr:`cells`) and ``[K, 8]``: the boxes that the bound is painted from."""
        self.batch, self.n = batch, n

    def bound(self, steps: tuple[int, ...]) -> tuple[torch.Tensor, ...]:
        """Per ``k`` of ``steps``, ``[B, N, N]`` bool: where the sources' obstacles may be ``k`` steps on."""
        _check_steps(steps)
        return _paint(self.cells[self.source], self.boxes, steps, self.batch, self.n)

    def same_as(self, other: Tracks) -> bool:
        """Whether ``other`` holds the very same tracks (so whatever is made from either is the same)."""
        if self is other:
            return True
        fields = ("cells", "hull", "carried", "source", "boxes")
        return (self.batch, self.n) == (other.batch, other.n) and all(
            getattr(self, f).shape == getattr(other, f).shape and torch.equal(getattr(self, f), getattr(other, f))
            for f in fields
        )

    def rows(self, mask: torch.Tensor, *, renumber: bool = True) -> Tracks:
        """The tracks of the robots of ``mask`` ``[B]`` alone: a batch of them, numbered as ``x[mask]``
        would be, or (``renumber=False``) the same batch, the other robots untracked."""
        keep, cells, batch, number = self._kept_cells(mask, renumber)
        kept = mask[self.cells[self.source, 0]]
        return Tracks(cells, self.hull[keep], number[self.source[kept]], self.boxes[kept], batch, self.n,
                      self.carried[keep])  # fmt: skip

    def _kept_cells(self, mask: torch.Tensor, renumber: bool) -> tuple[torch.Tensor, torch.Tensor, int, torch.Tensor]:
        """For :meth:`rows`: which sources are kept ``[M]``, their cells, the batch, and each kept
        source's new index (by old index ``[M]``)."""
        keep = mask[self.cells[:, 0]]
        cells, batch = self.cells[keep], self.batch
        if renumber:
            cells, batch = cells.clone(), int(mask.sum())
            cells[:, 0] = (mask.long().cumsum(0) - 1)[cells[:, 0]]
        return keep, cells, batch, keep.long().cumsum(0) - 1


def track(
    frames: Sequence[torch.Tensor],
    *,
    sources: torch.Tensor | None = None,
    speed: float = 1.0,
    levels: int = LEVELS,
    prior: Tracks | None = None,
    prior_levels: int = PRIOR_LEVELS,
    tables: Sequence[torch.Tensor] | None = None,
    walls: torch.Tensor | None = None,
) -> Tracks:
    """The motion hypotheses of :func:`tracked`, kept. With ``prior``, the tracks of the grid before
    the newest (the same robots; a robot left out of it starts afresh), a source whose obstacles were
    all tracked there starts from where their hulls put them now and is refined ``prior_levels``
    times; the others, as without one, ``levels`` times. Sound either way: a carried hull holds every
    obstacle that it held, moved one step on; a source that one of the cells around it may have fed
    untracked (a cell outside the last sources) or through a reflection starts afresh. ``tables``:
    :func:`summed` of each frame but the newest, where the caller keeps them from call to call. ``walls``
    ``[B, N, N]`` bool: cells taken for walls (:mod:`aenav.shield.walls`), where no obstacle moves unseen, so
    a source beside one may still start from the carried hulls.
    :func:`aenav.shield.binned.track_binned` keeps each source's hypotheses per velocity bin instead."""
    check_track(frames, speed, levels, prior_levels, prior, tables)
    grids = torch.stack([f > 0.5 for f in frames])  # [H, B, N, N]
    now = grids[-1]
    batch, n = now.shape[0], now.shape[-1]
    cells = (now if sources is None else now & sources).nonzero()  # [M, 3]: batch, row, column
    hull = _first_boxes(cells.shape[0], speed, now.device)
    if grids.shape[0] == 1:
        everyone = torch.arange(cells.shape[0], device=now.device)
        return Tracks(cells, hull, everyone, hull, batch, n)
    need = torch.full((cells.shape[0],), levels, device=now.device)
    warm = torch.zeros(cells.shape[0], dtype=torch.bool, device=now.device)
    if prior is not None:
        box, warm = _carried(cells, _unwalled(grids[-2], walls), prior, n)
        hull, need = torch.where(warm[:, None], box, hull), torch.where(warm, prior_levels, need)
    past = _Past.of(grids, tables, hull.dtype)
    here, base = cells[:, 1:, None].to(hull.dtype), past.base(cells)  # per source, once for every level
    done_source, done_boxes = [need.eq(0).nonzero().squeeze(1)], [hull[need.eq(0)]]
    active = None
    for level in range(int(need.max()) if need.numel() else 0):
        if level in (0, levels, prior_levels):  # the sources still refined change only where some need ends
            active = (need > level).nonzero().squeeze(1)
        parent, boxes = _refine(hull[active], level % 2, here[active], base[active], past, speed)
        source = active[parent]
        hull = _hull(hull, source, boxes)
        last = need[source] == level + 1  # sources refined for the last time: their boxes paint the bound
        done_source.append(source[last])
        done_boxes.append(boxes[last])
    return Tracks(cells, hull, torch.cat(done_source), torch.cat(done_boxes), batch, n, warm)


def check_track(frames: Sequence[torch.Tensor], speed: float, levels: int, prior_levels: int,
                prior: Tracks | None, tables: Sequence[torch.Tensor] | None) -> None:  # fmt: skip
    """The arguments every tracker takes: some grids, a speed limit in (0, 1] cells per step, levels,
    a prior of the same robots and map, one summed table per frame but the newest."""
    if not frames:
        raise ValueError("tracked needs at least one grid")
    if not (isinstance(speed, int | float) and not isinstance(speed, bool) and 0 < speed <= 1):
        raise ValueError(f"speed must be a number in (0, 1] cells per step, got {speed!r}")
    check_int("levels", levels, minimum=0)
    check_int("prior_levels", prior_levels, minimum=0)
    batch, n = frames[-1].shape[0], frames[-1].shape[-1]
    if prior is not None and (prior.batch != batch or prior.n != n):
        raise ValueError(f"prior tracks {prior.batch}×{prior.n}² for grids {batch}×{n}²")
    if tables is not None and len(tables) != len(frames) - 1:
        raise ValueError(f"tables must hold one table per frame but the newest, got {len(tables)} for {len(frames)}")


def _check_steps(steps: tuple[int, ...]) -> None:
    for k in steps:
        if isinstance(k, bool) or not isinstance(k, int) or k < 1:
            raise ValueError(f"steps must be positive integers, got {steps!r}")


def _unwalled(grid: torch.Tensor, walls: torch.Tensor | None) -> torch.Tensor:
    """``grid`` (bool) less ``walls`` (None: all of it): the occupied cells that may have fed a source untracked."""
    return grid if walls is None else grid & ~walls


_AROUND = torch.tensor([[dr, dc] for dr in (-1, 0, 1) for dc in (-1, 0, 1)])
"""The cells that an obstacle of at most a cell per step and axis can have come from."""


def _carried(cells: torch.Tensor, before: torch.Tensor, prior: Tracks, n: int) -> tuple[torch.Tensor, torch.Tensor]:
    """``[M, 8]`` and ``[M]`` bool: each source's hull of the carried boxes that reach its cell, and
    whether it may use it: every occupied cell around it in the grid ``before`` was a source of
    ``prior``, none of whose obstacles may have reflected since, and some carried box reaches it."""
    around, index, known, unknown = _neighbours(cells, before, prior, n)
    hulls = torch.cat([prior.hull, prior.hull.new_zeros(1, 8)])  # a last row for the cells it never tracked
    box = hulls[index]  # [M, 9, 8]
    place_lo, place_hi, vel_lo, vel_hi = (box[..., [i, i + 4]] for i in range(4))  # [M, 9, 2] each
    here = around.to(box.dtype)
    lo, hi = here + place_lo + vel_lo - _EPS, here + place_hi + vel_hi + _EPS  # now, had it not reflected
    reflected = (known & ((lo <= 0) | (hi >= n)).any(-1)).any(1)
    lo, hi = lo - cells[:, None, 1:], hi - cells[:, None, 1:]  # in the source's cell
    reaches = known & ((lo <= 1) & (hi >= 0)).all(-1)
    far = torch.tensor(float("inf"), device=box.device)
    lows = [torch.where(reaches[..., None], x, far).amin(1) for x in (lo.clamp(0, 1), vel_lo)]
    highs = [torch.where(reaches[..., None], x, -far).amax(1) for x in (hi.clamp(0, 1), vel_hi)]
    out = torch.stack([lows[0], highs[0], lows[1], highs[1]], -1)  # [M, 2 axes, 4]
    return out.flatten(1), ~unknown & ~reflected & reaches.any(1)


def _neighbours(cells: torch.Tensor, before: torch.Tensor, prior: Tracks, n: int
                ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:  # fmt: skip
    """What a carry needs of each source's 3×3 cells in the grid ``before``: the cells ``[M, 9, 2]``
    (clamped to the map), the index of ``prior``'s source there ``[M, 9]`` (−1: none), whether it
    is one ``[M, 9]``, and whether an occupied cell there was none of ``prior``'s sources ``[M]``."""
    around = cells[:, None, 1:] + _AROUND.to(cells.device)  # [M, 9, 2]
    inside = ((around >= 0) & (around < n)).all(-1)
    around = around.clamp(0, n - 1)
    flat = (cells[:, :1] * n + around[..., 0]) * n + around[..., 1]  # [M, 9]
    index = torch.full((before.numel(),), -1, dtype=torch.long, device=cells.device)
    prior_flat = (prior.cells[:, 0] * n + prior.cells[:, 1]) * n + prior.cells[:, 2]
    index[prior_flat] = torch.arange(prior.cells.shape[0], device=cells.device)
    index = index[flat]
    known = inside & (index >= 0)
    unknown = (inside & before.reshape(-1)[flat] & ~known).any(1)
    return around, index, known, unknown


def _first_boxes(m: int, speed: float, device: torch.device) -> torch.Tensor:
    """``[M, 8]``: per axis (rows, then columns) the place in the cell [0, 1] and the velocity
    [−speed, speed], as (place low, place high, velocity low, velocity high), faces inset."""
    axis = torch.tensor([_INSET, 1.0 - _INSET, _INSET - speed, speed - _INSET], device=device)
    return axis.repeat(2).expand(m, 8).clone()


_QUARTERS = torch.tensor([[(c >> 2 * d) & 3 for d in range(2)] for c in range(16)])
"""The 16 children of a split: which quarter of the place and of the velocity each takes."""


def _split(hull: torch.Tensor, axis: int) -> torch.Tensor:
    """``[16M, 8]``: each hull's 16 children along ``axis`` (0: rows, 1: columns), its place and its
    velocity intervals there cut in quarters (a quarter, not a half: a set that straddles the middle
    still shrinks), hull by hull (child ``i`` is hull ``i // 16``'s). With :func:`_consistent`, the
    rule that :func:`_refine`, which the trackers run, computes per parent (``tests/shield/``)."""
    part = hull[:, 4 * axis : 4 * axis + 4]  # [M, 4]: place lo, hi, velocity lo, hi
    lo, width = part[:, 0::2], (part[:, 1::2] - part[:, 0::2]) / 4  # [M, 2] each
    child_lo = lo[:, None] + _QUARTERS.to(hull.device, hull.dtype) * width[:, None]  # [M, 16, 2]
    children = hull[:, None].repeat(1, 16, 1)
    children[..., 4 * axis : 4 * axis + 4] = torch.stack((child_lo, child_lo + width[:, None]), -1).flatten(2)
    return children.flatten(0, 1)


def _hull(hull: torch.Tensor, source: torch.Tensor, boxes: torch.Tensor) -> torch.Tensor:
    """Each source's smallest box holding its kept children (a source with none keeps its hull: a
    true obstacle always keeps one, so that happens only where float slack decides). One ``amin``
    for every face: the high faces negated (exactly), their ``amax`` an ``amin``."""
    sign = _FACES.to(hull.device, hull.dtype)
    index = source[:, None].expand(-1, 8)
    return (hull * sign).scatter_reduce(0, index, boxes * sign, "amin", include_self=False).mul_(sign)


_FACES = torch.tensor([1.0, -1.0] * 4)
"""A box's low faces (kept) and high faces (negated), in its layout."""


def summed(grid: torch.Tensor) -> torch.Tensor:
    """The summed-area table ``[B, N + 1, N + 1]`` (int32, a zero row and column first) of a grid's
    occupied cells: how :func:`track` tests a box against an older frame in four reads."""
    table = (grid > 0.5).int().cumsum(-1, dtype=torch.int32).cumsum(-2, dtype=torch.int32)
    return torch.nn.functional.pad(table, (1, 0, 1, 0))


def _span(cells: torch.Tensor, boxes: torch.Tensor, steps: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """``[M, 2, K]`` each: the lowest and highest unreflected position, per axis, that a box allows
    ``steps`` ``[K]`` (≥ 0) steps from now (:func:`_consistent` reads the steps back itself)."""
    here = cells[:, 1:, None].to(boxes.dtype)
    lo = here + boxes[:, [0, 4], None] + boxes[:, [2, 6], None] * steps
    hi = here + boxes[:, [1, 5], None] + boxes[:, [3, 7], None] * steps
    return lo, hi


class _Past:
    """The older frames' summed tables, laid out for :func:`_consistent`'s reads, and what every
    level's test of them shares (made once per :func:`track`)."""

    def __init__(self, tables: torch.Tensor, n: int, dtype: torch.dtype) -> None:
        history = tables.shape[0]
        self.n, self.side = n, n + 1
        back = torch.arange(1, history + 1, device=tables.device, dtype=dtype)  # steps back, j
        self.coef = -back  # [J]
        self.frame = (history - back.long()) * tables.shape[1]  # [J]: where frame j back's tables start
        self.flat = tables.reshape(-1)

    @classmethod
    def of(cls, grids: torch.Tensor, tables: Sequence[torch.Tensor] | None, dtype: torch.dtype) -> _Past:
        """From the tracker's ``grids`` ``[H, B, N, N]``, with the caller's ``tables`` where it keeps them."""
        tables = [summed(f) for f in grids[:-1]] if tables is None else tables
        return cls(torch.stack(list(tables)), grids.shape[-1], dtype)

    def base(self, cells: torch.Tensor) -> torch.Tensor:
        """``[M, J]``: where the table of the frame j back of each cell's robot starts in :attr:`flat`."""
        return (self.frame + cells[:, :1]) * (self.side * self.side)


def _consistent(here: torch.Tensor, base: torch.Tensor, boxes: torch.Tensor, past: _Past, speed: float
                ) -> torch.Tensor:  # fmt: skip
    """``[M]`` bool: the boxes whose obstacle is possible: at most ``speed`` fast, and seen in every
    older frame (while no reflection can lie between it and now). ``here`` ``[M, 2, 1]``: each box's
    source cell; ``base`` ``[M, J]``: :meth:`_Past.base` of it. Both axes, both faces and every frame
    at once, the four corner reads of each summed table in one gather. The trackers run :func:`_refine`,
    which computes this per parent of 16 children; this box-by-box form is its reference."""
    n, side = past.n, past.side
    box = boxes.view(-1, 2, 4)  # [M, axis, (place lo, place hi, velocity lo, velocity hi)]
    vel = box[..., 2:]
    slowest = vel[..., 0].clamp(min=0) - vel[..., 1].clamp(max=0)  # 0 where the range holds 0
    fast_enough = slowest.square().sum(1) <= speed * speed + _EPS
    # The lowest and highest unreflected positions j steps back: place lo − v hi·j, place hi − v lo·j.
    lo = (here + box[..., 0:1]) + box[..., 3:4] * past.coef  # [M, axis, J]
    hi = (here + box[..., 1:2]) + box[..., 2:3] * past.coef
    inside = ((lo > _EPS) & (hi < n - _EPS)).all(1).cummin(1).values  # [M, J]: no reflection can lie between
    first = (lo - _EPS).floor().long().clamp(0, n - 1)
    last = (hi + _EPS).floor().long().clamp(0, n - 1) + 1  # one past the range's last cell
    rows = torch.stack((first[:, 0], last[:, 0]), 1) * side + base[:, None]  # [M, face, J]
    corner = rows[:, :, None] + torch.stack((first[:, 1], last[:, 1]), 1)[:, None]  # [M, row face, column face, J]
    at = past.flat[corner]
    seen = (at[:, 1, 1] - at[:, 0, 1] - at[:, 1, 0] + at[:, 0, 0]) > 0
    return fast_enough & (seen | ~inside).all(1)


@functools.lru_cache(maxsize=16)
def _steps4(device: torch.device, dtype: torch.dtype) -> torch.Tensor:
    """A quarter's index along an interval (0..3): where :func:`_split`'s children start, in widths; made
    once per device and dtype (:func:`_refine` runs a dozen times a decision; never written to)."""
    with torch.inference_mode(False):  # a plain tensor, whatever mode first asks for it
        return torch.arange(4, device=device, dtype=dtype)


REFINE_PARENTS = 2048
"""Parents per pass of :func:`_refine`. Its temporaries are ``[P, 16, J]`` per face, and a batch of robots
has tens of thousands of parents: at once, they take hundreds of MB per decision, which the allocator
returns to the system and faults in again at every call. Passes of this many keep them a few MB
(``sota_runs/benchmarks/passes/``: about a fifth off a batch decision)."""


def _refine(parents: torch.Tensor, axis: int, here: torch.Tensor, base: torch.Tensor, past: _Past, speed: float
            ) -> tuple[torch.Tensor, torch.Tensor]:  # fmt: skip
    """:func:`_refine_pass` in passes of :data:`REFINE_PARENTS` parents: the same values."""
    if len(parents) <= REFINE_PARENTS:
        return _refine_pass(parents, axis, here, base, past, speed)
    starts = range(0, len(parents), REFINE_PARENTS)
    passes = [_refine_pass(parents[i : i + REFINE_PARENTS], axis, here[i : i + REFINE_PARENTS],
                           base[i : i + REFINE_PARENTS], past, speed) for i in starts]  # fmt: skip
    parent = torch.cat([parent + i for (parent, _), i in zip(passes, starts, strict=True)])
    return parent, torch.cat([children for _, children in passes])


def _refine_pass(parents: torch.Tensor, axis: int, here: torch.Tensor, base: torch.Tensor, past: _Past, speed: float
                 ) -> tuple[torch.Tensor, torch.Tensor]:  # fmt: skip
    """:func:`_split` ``parents`` ``[P, 8]`` along ``axis`` and keep the children that :func:`_consistent`
    keeps: each kept child's parent ``[C]`` (in the children's order) and its box ``[C, 8]``, the same
    values bit for bit. The 16 children of a parent share its other axis, and a child's place and
    velocity quarters enter its ranges as a sum, so whatever depends on the other axis, on the place
    quarter alone or on the velocity quarter alone is made once per parent, quarter or pair; only the
    ranges along ``axis`` and the summed-table reads are made per child. ``here`` ``[P, 2, 1]`` and
    ``base`` ``[P, J]``: the parents' source cells and :meth:`_Past.base` of them. This is the trackers'
    hot loop (``sota_runs/benchmarks/parts/``)."""
    n, side, coef, other = past.n, past.side, past.coef, 1 - axis
    box = parents.view(-1, 2, 4)  # [P, axis, (place lo, hi, velocity lo, hi)]
    part, rest = box[:, axis], box[:, other]
    width = (part[:, 1::2] - part[:, 0::2]) / 4  # [P, 2]: a quarter of the place's and of the velocity's range
    lows = part[:, 0::2, None] + _steps4(parents.device, parents.dtype) * width[..., None]  # [P, 2, 4]
    (place_lo, vel_lo), (place_hi, vel_hi) = lows.unbind(1), (lows + width[..., None]).unbind(1)  # as _split's
    # [P, velocity quarter, place quarter, J]: a child c of a parent is its (c >> 2, c & 3), as in _QUARTERS.
    slowest = vel_lo.clamp(min=0) - vel_hi.clamp(max=0)  # [P, 4]
    rest_slowest = rest[:, 2].clamp(min=0) - rest[:, 3].clamp(max=0)  # [P]
    fast_enough = slowest.square() + rest_slowest.square()[:, None] <= speed * speed + _EPS
    at = here[:, axis]  # [P, 1]
    lo = ((at + place_lo)[:, None, :, None] + (vel_hi[..., None] * coef)[:, :, None]).flatten(1, 2)  # [P, 16, J]
    hi = ((at + place_hi)[:, None, :, None] + (vel_lo[..., None] * coef)[:, :, None]).flatten(1, 2)
    rest_lo = (here[:, other] + rest[:, 0:1]) + rest[:, 3:4] * coef  # [P, J]
    rest_hi = (here[:, other] + rest[:, 1:2]) + rest[:, 2:3] * coef
    inside = (lo > _EPS) & (hi < n - _EPS) & ((rest_lo > _EPS) & (rest_hi < n - _EPS))[:, None]
    inside = inside.to(torch.uint8).cumprod(2).bool()  # [P, 16, J]: no reflection can lie between (cummin: 7× slower)

    def cells(lo: torch.Tensor, hi: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The first cell and one past the last of each range, in place (clamped before the floor: the same cells)."""
        first = lo.sub_(_EPS).clamp_(0, n - 1).floor_().long()
        return first, hi.add_(_EPS).clamp_(0, n - 1).floor_().add_(1).long()

    first, last = cells(lo, hi)
    faces = [x[:, None] for x in cells(rest_lo, rest_hi)]  # [P, 1, J]: the other axis's
    if axis == 0:  # the split axis is the rows: a child's row times the side, plus the parent's column and table
        split, offsets = (first.mul_(side), last.mul_(side)), [c + base[:, None] for c in faces]
    else:
        split, offsets = (first, last), [r * side + base[:, None] for r in faces]
    # read[i][k]: the table at split-axis face i and other-axis face k (0: first, 1: one past the last) ...
    read = [[torch.take(past.flat, split[i] + offsets[k]) for k in (0, 1)] for i in (0, 1)]
    if axis == 1:  # ... then at row face i and column face k
        read = [[read[k][i] for k in (0, 1)] for i in (0, 1)]
    seen = (read[1][1] - read[0][1] - read[1][0] + read[0][0]) > 0
    keep = fast_enough[..., None] & (seen | ~inside).all(2).view(-1, 4, 4)  # [P, velocity, place quarter]
    which = keep.flatten().nonzero().squeeze(1)
    parent, child = which // 16, which % 16
    pick_place, pick_vel = (parent, child % 4), (parent, child // 4)
    children = parents[parent]
    children[:, 4 * axis : 4 * axis + 4] = torch.stack(
        (place_lo[pick_place], place_hi[pick_place], vel_lo[pick_vel], vel_hi[pick_vel]), 1
    )
    return parent, children


def _paint(
    cells: torch.Tensor, boxes: torch.Tensor, steps: tuple[int, ...], batch: int, n: int
) -> tuple[torch.Tensor, ...]:
    """Per ``k``, the union of the boxes' cells ``k`` steps ahead, beyond-border cells folded back."""
    pad = max(steps) + 2
    side = n + 2 * pad
    lo, hi = _span(cells, boxes, torch.tensor(steps, dtype=boxes.dtype, device=boxes.device))
    first = (lo - _EPS).floor().long().clamp(1 - pad, n + pad - 2) + pad  # [M, 2, K]
    last = (hi + _EPS).floor().long().clamp(1 - pad, n + pad - 2) + pad + 1  # exclusive
    width = side + 1
    # A difference image per step: +1/−1 at each rectangle's corners (all four at once), summed up;
    # one image per step (a batch's images of every step at once run slower), folded all at once.
    image = cells[:, 0, None] * (width * width)  # [M, 1]
    signs = torch.tensor([1, -1, -1, 1], device=boxes.device, dtype=torch.int32).repeat_interleave(len(cells))
    canvases = []
    for i in range(len(steps)):
        f, e = first[:, :, i], last[:, :, i]
        rows = torch.stack((f[:, 0], f[:, 0], e[:, 0], e[:, 0]))  # [4, M]: the corners' rows and columns
        cols = torch.stack((f[:, 1], e[:, 1], f[:, 1], e[:, 1]))
        marks = torch.zeros(batch * width * width, device=boxes.device, dtype=torch.int32)
        marks.index_add_(0, (image.T + rows * width + cols).flatten(), signs)
        counts = marks.view(batch, width, width).cumsum(1, dtype=torch.int32).cumsum(2, dtype=torch.int32)  # not int64
        canvases.append(counts[:, :side, :side] > 0)
    return _fold(torch.cat(canvases), pad, n).split(batch)


def _fold(canvas: torch.Tensor, pad: int, n: int) -> torch.Tensor:
    """The map's cells of a canvas padded by ``pad``, each OR-ed with its mirror beyond the border."""
    rows = canvas[:, pad : pad + n].clone()
    rows[:, :pad] |= canvas[:, :pad].flip(1)
    rows[:, n - pad :] |= canvas[:, pad + n :].flip(1)
    out = rows[:, :, pad : pad + n].clone()
    out[:, :, :pad] |= rows[:, :, :pad].flip(2)
    out[:, :, n - pad :] |= rows[:, :, pad + n :].flip(2)
    return out
