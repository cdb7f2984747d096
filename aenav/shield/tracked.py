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

Reflections. An obstacle reflects when its centre would leave the map. Going back, the first
reflection puts the unreflected position on or beyond the border (its mirror), so a box is tested
only while its unreflected positions stay inside the map; after that, older frames say nothing
about it. Reflections ahead are unfolded, as in :mod:`aenav.shield.reachable`. Frames that are all
occupied (a history too short, or an episode restarted) allow every box, so the bound is sound from
the first grid on. It is sound against the task's own dynamics (``tests/shield/test_tracked.py``).
"""

from __future__ import annotations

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
    for k in steps:
        if isinstance(k, bool) or not isinstance(k, int) or k < 1:
            raise ValueError(f"steps must be positive integers, got {steps!r}")
    if not frames:
        raise ValueError("tracked needs at least one grid")
    if not (isinstance(speed, int | float) and not isinstance(speed, bool) and 0 < speed <= 1):
        raise ValueError(f"speed must be a number in (0, 1] cells per step, got {speed!r}")
    check_int("levels", levels, minimum=0)
    grids = torch.stack([f > 0.5 for f in frames])  # [H, B, N, N]
    now = grids[-1]
    batch, n = now.shape[0], now.shape[-1]
    cells = (now if sources is None else now & sources).nonzero()  # [M, 3]: batch, row, column
    hull = _first_boxes(cells.shape[0], speed, now.device)
    source, boxes = torch.arange(cells.shape[0], device=now.device), hull
    if grids.shape[0] > 1:
        tables = _summed(grids[:-1])
        for level in range(levels):
            source, boxes = _split(hull, level % 2)
            keep = _consistent(cells[source], boxes, tables, n, speed)
            source, boxes = source[keep], boxes[keep]
            hull = _hull(hull, source, boxes)
    return _paint(cells[source], boxes, steps, batch, n)


def _first_boxes(m: int, speed: float, device: torch.device) -> torch.Tensor:
    """``[M, 8]``: per axis (rows, then columns) the place in the cell [0, 1] and the velocity
    [−speed, speed], as (place low, place high, velocity low, velocity high), faces inset."""
    axis = torch.tensor([_INSET, 1.0 - _INSET, _INSET - speed, speed - _INSET], device=device)
    return axis.repeat(2).expand(m, 8).clone()


_QUARTERS = torch.tensor([[(c >> 2 * d) & 3 for d in range(2)] for c in range(16)])
"""The 16 children of a split: which quarter of the place and of the velocity each takes."""


def _split(hull: torch.Tensor, axis: int) -> tuple[torch.Tensor, torch.Tensor]:
    """Each hull's 16 children along ``axis`` (0: rows, 1: columns): its place and its velocity
    intervals there cut in quarters (a quarter, not a half: a set that straddles the middle still
    shrinks); ``source`` ``[16M]`` says whose child each is."""
    part = hull[:, 4 * axis : 4 * axis + 4]  # [M, 4]: place lo, hi, velocity lo, hi
    lo, width = part[:, 0::2], (part[:, 1::2] - part[:, 0::2]) / 4  # [M, 2] each
    quarter = _QUARTERS.to(hull.device, hull.dtype)  # [16, 2]
    child_lo = lo[:, None] + quarter * width[:, None]  # [M, 16, 2]
    children = hull[:, None].repeat(1, 16, 1)
    children[..., 4 * axis + 0 : 4 * axis + 4 : 2] = child_lo
    children[..., 4 * axis + 1 : 4 * axis + 4 : 2] = child_lo + width[:, None]
    source = torch.arange(hull.shape[0], device=hull.device).repeat_interleave(16)
    return source, children.flatten(0, 1)


def _hull(hull: torch.Tensor, source: torch.Tensor, boxes: torch.Tensor) -> torch.Tensor:
    """Each source's smallest box holding its kept children (a source with none keeps its hull: a
    true obstacle always keeps one, so that happens only where float slack decides)."""
    index = source[:, None].expand(-1, 4)
    out = hull.clone()
    out[:, 0::2] = hull[:, 0::2].scatter_reduce(0, index, boxes[:, 0::2], "amin", include_self=False)
    out[:, 1::2] = hull[:, 1::2].scatter_reduce(0, index, boxes[:, 1::2], "amax", include_self=False)
    return out


def _summed(grids: torch.Tensor) -> torch.Tensor:
    """Summed-area tables ``[H, B, N + 1, N + 1]`` of the older frames (a zero row and column first)."""
    table = grids.int().cumsum(-1).cumsum(-2)
    return torch.nn.functional.pad(table, (1, 0, 1, 0))


def _span(cells: torch.Tensor, boxes: torch.Tensor, coef: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """``[M, 2, C]`` each: the lowest and highest unreflected position, per axis, that a box allows
    ``coef`` ``[C]`` steps from now (negative: back)."""
    here = cells[:, 1:, None].to(boxes.dtype)
    vel_lo, vel_hi = boxes[:, [2, 6], None], boxes[:, [3, 7], None]
    ahead = coef >= 0
    lo = here + boxes[:, [0, 4], None] + torch.where(ahead, vel_lo, vel_hi) * coef
    hi = here + boxes[:, [1, 5], None] + torch.where(ahead, vel_hi, vel_lo) * coef
    return lo, hi


def _consistent(cells: torch.Tensor, boxes: torch.Tensor, tables: torch.Tensor, n: int, speed: float) -> torch.Tensor:
    """``[M]`` bool: the boxes whose obstacle is possible: at most ``speed`` fast, and seen in every
    older frame (while no reflection can lie between it and now)."""
    vel_lo, vel_hi = boxes[:, [2, 6]], boxes[:, [3, 7]]  # [M, 2] (rows, columns)
    slowest = torch.where((vel_lo <= 0) & (vel_hi >= 0), 0.0, torch.minimum(vel_lo.abs(), vel_hi.abs()))
    fast_enough = slowest.square().sum(1) <= speed * speed + _EPS
    history = tables.shape[0]
    j = torch.arange(1, history + 1, device=boxes.device, dtype=boxes.dtype)  # steps back
    lo, hi = _span(cells, boxes, -j)
    inside = ((lo > _EPS) & (hi < n - _EPS)).all(1).cummin(1).values  # [M, J]: no reflection can lie between
    first = (lo - _EPS).floor().long().clamp(0, n - 1)
    last = (hi + _EPS).floor().long().clamp(0, n - 1)
    frame = (history - j.long()).expand(cells.shape[0], -1)  # [M, J]: the table of the frame j steps back
    side = n + 1
    base = (frame * tables.shape[1] + cells[:, :1]) * side * side  # [M, J]
    flat = tables.reshape(-1)

    def at(r: torch.Tensor, c: torch.Tensor) -> torch.Tensor:
        return flat[base + r * side + c]

    r0, c0, r1, c1 = first[:, 0], first[:, 1], last[:, 0] + 1, last[:, 1] + 1
    seen = (at(r1, c1) - at(r0, c1) - at(r1, c0) + at(r0, c0)) > 0
    return fast_enough & (seen | ~inside).all(1)


def _paint(
    cells: torch.Tensor, boxes: torch.Tensor, steps: tuple[int, ...], batch: int, n: int
) -> tuple[torch.Tensor, ...]:
    """Per ``k``, the union of the boxes' cells ``k`` steps ahead, beyond-border cells folded back."""
    pad = max(steps) + 2
    side = n + 2 * pad
    lo, hi = _span(cells, boxes, torch.tensor(steps, dtype=boxes.dtype, device=boxes.device))
    first = (lo - _EPS).floor().long().clamp(1 - pad, n + pad - 2) + pad  # [M, 2, K]
    last = (hi + _EPS).floor().long().clamp(1 - pad, n + pad - 2) + pad + 1  # exclusive
    b = cells[:, 0]
    ones = torch.ones(b.shape[0], device=boxes.device, dtype=torch.int32)
    out = []
    for i in range(len(steps)):
        marks = torch.zeros(batch, (side + 1) * (side + 1), device=boxes.device, dtype=torch.int32)
        f, e = first[:, :, i], last[:, :, i]
        corners = ((f[:, 0], f[:, 1], 1), (f[:, 0], e[:, 1], -1), (e[:, 0], f[:, 1], -1), (e[:, 0], e[:, 1], 1))
        for r, c, sign in corners:  # a difference image: +1/−1 at each rectangle's corners, summed up
            marks.index_put_((b, r * (side + 1) + c), ones * sign, accumulate=True)
        canvas = marks.view(batch, side + 1, side + 1).cumsum(1).cumsum(2)[:, :side, :side] > 0
        out.append(_fold(canvas, pad, n))
    return tuple(out)


def _fold(canvas: torch.Tensor, pad: int, n: int) -> torch.Tensor:
    """The map's cells of a canvas padded by ``pad``, each OR-ed with its mirror beyond the border."""
    rows = canvas[:, pad : pad + n].clone()
    rows[:, :pad] |= canvas[:, :pad].flip(1)
    rows[:, n - pad :] |= canvas[:, pad + n :].flip(1)
    out = rows[:, :, pad : pad + n].clone()
    out[:, :, :pad] |= rows[:, :, :pad].flip(2)
    out[:, :, n - pad :] |= rows[:, :, pad + n :].flip(2)
    return out
