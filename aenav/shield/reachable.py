"""Where moving obstacles can be k steps ahead, from the last few grids alone.

TASK.md's obstacles move in straight lines, at most one cell per step (v_max·dt ≤ the cell
size at the defaults), and reflect off the border; a robot sees only occupancy. Each
obstacle's cell came from one of the 3×3 cells occupied the frame before, so the last three
grids bound its motion per axis: a change of cell gives the sign of its velocity (a
reflection never changes the cell, so the sign is not a reflection's), two steps in one cell
bound its speed below half a cell per step, and no history leaves the speed limit alone. The
union over every chain of cells that the frames allow is a superset of where obstacles can
be (sound, tested against the task's own dynamics), and much smaller than inflating every
obstacle by k cells. Future reflections are exact by unfolding: cells beyond the border fold
back onto the map. An obstacle that stayed on a border cell may have just reflected, so
along that axis it keeps the plain k-cell bound.

The frames may be windows of the map (``origin``: the map cell of window cell (0, 0)), so
that a shield computes the bound only around each robot; cells near a window's own edge
then lack the obstacles beyond it, and only the centre is exact.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

import torch


def reachable(
    frames: Sequence[torch.Tensor],
    steps: int | tuple[int, ...],
    *,
    origin: torch.Tensor | None = None,
    grid_size: int | None = None,
) -> torch.Tensor | tuple[torch.Tensor, ...]:
    """``[B, S, S]`` bool: the cells that an obstacle may occupy ``steps`` steps after the
    newest of ``frames`` (one to three grids ``[B, S, S]``, oldest first); a tuple of
    ``steps`` gives one bound each. ``origin`` ``[B, 2]`` (row, column) places windows of
    an N×N map (``grid_size``); without it the frames are the whole map."""
    many = isinstance(steps, tuple)
    horizons = steps if many else (steps,)
    for k in horizons:
        if isinstance(k, bool) or not isinstance(k, int) or k < 1:
            raise ValueError(f"steps must be positive integers, got {steps!r}")
    if not 1 <= len(frames) <= 3:
        raise ValueError(f"reachable takes one to three grids, got {len(frames)}")
    frames = [f > 0.5 for f in frames[-3:]]
    now = frames[-1]
    size = now.shape[-1]
    if origin is None:
        origin = torch.zeros(now.shape[0], 2, dtype=torch.long, device=now.device)
    n = size if grid_size is None else grid_size
    index = origin[:, :, None] + torch.arange(size, device=now.device)  # [B, 2, S]: map rows, map columns
    sources = _sources(frames, (index == 0) | (index == n - 1))
    bounds = _spread(sources, horizons, index, n)
    return bounds if many else bounds[0]


def velocity_signs(frames: Sequence[torch.Tensor]) -> torch.Tensor:
    """The motion estimate behind the bound, per occupied cell of the newest of ``frames`` (two or
    three whole grids ``[B, N, N]``): ``[B, 2, N, N]`` int8, the sign of the velocity along rows (y)
    and along columns (x) where every chain of cells the frames allow agrees on it, else 0 (slow,
    unknown, ambiguous, or a free cell)."""
    if not 2 <= len(frames) <= 3:
        raise ValueError(f"velocity_signs takes two or three grids, got {len(frames)}")
    grids = [f > 0.5 for f in frames[-3:]]
    n = grids[-1].shape[-1]
    index = torch.arange(n, device=grids[-1].device).expand(grids[-1].shape[0], 2, n)
    kinds = _sources(grids, (index == 0) | (index == n - 1))  # [B, 4 row kinds, 4 column kinds, N, N]
    signs = []
    for by_kind in (kinds, kinds.transpose(1, 2)):  # this axis's kind first
        plus, minus, rest = by_kind[:, 0].any(1), by_kind[:, 1].any(1), by_kind[:, 2:].flatten(1, 2).any(1)
        sign = torch.zeros(grids[-1].shape, dtype=torch.int8, device=grids[-1].device)
        sign[plus & ~minus & ~rest] = 1
        sign[minus & ~plus & ~rest] = -1
        signs.append(sign)
    return torch.stack(signs, 1)


def _sources(frames: list[torch.Tensor], edge: torch.Tensor) -> torch.Tensor:
    """``[B, 4, 4, S, S]``: occupied cells by how each axis (rows, then columns) may move, in the
    order of :data:`_KINDS`: ``+``/``-`` (that sign), ``s`` (under half a cell per step) or ``u``
    (unknown), from every chain of cells the frames allow.

    A chain is the newest cell's last change ``d`` per axis and the one before, ``p``. Per axis
    they fall in five groups, each with one ``d``: moved (``d = ±1``, any ``p``: the sign of ``d``)
    or stayed (``d = 0``; then ``p = +1``, ``-1`` or ``0``: the sign of ``p``, or slow). So the
    cells of a group pair are the newest grid AND the middle one shifted by ``d`` AND the oldest
    shifted by ``d + p``, OR-ed over the group's ``p`` (a window), computed for all 5 × 5 pairs at
    once. A chain that stayed on a border cell may hide a reflection: that axis becomes ``u``."""
    now = frames[-1]
    if len(frames) == 1:
        kinds = torch.zeros(now.shape[0], 4, 4, *now.shape[1:], dtype=torch.bool, device=now.device)
        kinds[:, 3, 3] = now
        return kinds
    rows, cols = edge[:, 0, :, None], edge[:, 1, None, :]  # [B, S, 1], [B, 1, S]
    if len(frames) == 2:  # one change per axis: its sign, or unknown where the cell stayed
        cells = now[:, None, None] & _shifted(frames[0], 1)  # [:, 1 - d_row, 1 - d_col]
        return _moved(_moved(cells, 1), 2)
    # Per axis, the five groups' shifts of the middle frame (by d) and OR-ed shifts of the oldest (by
    # every d + p of the group): separable, columns first, then rows of each column group.
    middle = _group_shifts(_group_shifts(frames[1], -1, _LAST), -2, _LAST)  # [B, 5 row, 5 column groups, S, S]
    oldest = _group_shifts(_group_shifts(frames[0], -1, _OLDEST), -2, _OLDEST)
    return _grouped(_grouped(now[:, None, None] & middle & oldest, 1, rows[:, None]), 2, cols[:, None])


_KINDS = "+-su"
_GROUPS = ((1, (0, 1, 2)), (-1, (-2, -1, 0)), (0, (1,)), (0, (-1,)), (0, (0,)))
"""Per axis: moved +, moved −, stayed after +, stayed after −, stayed twice; each as its last
change ``d`` and the offsets ``d + p`` of the oldest frame that it allows."""


_LAST = tuple((d,) for d, _ in _GROUPS)
_OLDEST = tuple(offsets for _, offsets in _GROUPS)


def _group_shifts(x: torch.Tensor, dim: int, groups: tuple[tuple[int, ...], ...]) -> torch.Tensor:
    """``[B, G, ...]``: per group of shifts (each ``|m| ≤ 2``), ``x`` ``[B, ..., S, S]`` shifted along
    ``dim`` (−2: rows, −1: columns) by each ``m`` of the group (``out[c] = x[c − m]``, False
    outside), OR-ed; the new dim of groups comes after the batch."""
    size = x.shape[dim]
    padded = torch.nn.functional.pad(x, (2, 2) if dim == -1 else (0, 0, 2, 2))
    shifts = {m: padded.narrow(dim, 2 - m, size) for m in range(-2, 3)}
    return torch.stack([functools.reduce(torch.logical_or, (shifts[m] for m in group)) for group in groups], 1)


def _shifted(grid: torch.Tensor, r: int) -> torch.Tensor:
    """``[B, 2r+1, 2r+1, S, S]`` (a view): ``[:, r - di, r - dj]`` is ``grid`` shifted by
    ``(di, dj)`` (``out[i, j] = grid[i − di, j − dj]``, False outside), for every shift of up to
    ``r`` cells per axis."""
    batch, size = grid.shape[0], grid.shape[-1]
    padded = torch.zeros(batch, size + 2 * r, size + 2 * r, dtype=torch.bool, device=grid.device)
    padded[:, r : r + size, r : r + size] = grid
    return padded.unfold(1, size, 1).unfold(2, size, 1)


def _grouped(x: torch.Tensor, dim: int, edge: torch.Tensor) -> torch.Tensor:
    """The five groups of :data:`_GROUPS` along ``dim`` → the four kinds ``+ - s u``; a group that
    stayed counts as ``u`` on a border cell (``edge``)."""
    plus, minus, after_plus, after_minus, still = x.unbind(dim)
    stayed = after_plus | after_minus | still
    inside = ~edge
    kinds = (plus | (after_plus & inside), minus | (after_minus & inside), still & inside, stayed & edge)
    return torch.stack(kinds, dim)


def _moved(x: torch.Tensor, dim: int) -> torch.Tensor:
    """Shifts ``1 - d`` (``d`` = +1, 0, −1) along ``dim`` → the four kinds (no ``s``: one change
    says nothing of speed; a cell that stayed is unknown)."""
    plus, stayed, minus = x.unbind(dim)
    return torch.stack((plus, minus, torch.zeros_like(plus), stayed), dim)


def _spread(kinds: torch.Tensor, steps: tuple[int, ...], index: torch.Tensor, n: int) -> tuple[torch.Tensor, ...]:
    """Per ``k`` of ``steps``, dilate each kind of source by its ``k``-step window (``+``: 0…k cells,
    ``-``: −k…0, ``s``: ±⌈k/2⌉, ``u``: ±k), rows then columns, then fold beyond-border cells back:
    all ``k`` in one fold, each canvas padded to the largest ``k`` (the padding is free, so it folds
    nothing in)."""
    largest, batch = max(steps), kinds.shape[0]
    canvases = [torch.nn.functional.pad(_dilate(_dilate(kinds, k, 3), k, 3), (largest - k,) * 4) for k in steps]
    folded = _fold(torch.cat(canvases), largest, index.repeat(len(steps), 1, 1), n)
    return folded.split(batch)


def _dilate(kinds: torch.Tensor, k: int, dim: int) -> torch.Tensor:
    """OR over the kinds of dim 1 of each kind's cells shifted by every ``m`` of its window, along
    ``dim`` (which grows by ``2k``: ``out[c]`` holds the sources at ``c − k − m``); dim 1 goes."""
    s = math.ceil(k / 2)
    plus, minus, slow, unknown = kinds.unbind(1)
    back, ahead = unknown | minus, unknown | plus  # the kinds whose windows reach m < −s, m > s
    near_back, near_ahead = back | slow, ahead | slow  # −s ≤ m < 0, 0 < m ≤ s
    size = kinds.shape[dim]
    shape = list(unknown.shape)
    shape[dim - 1] += 2 * k
    out = torch.zeros(shape, dtype=torch.bool, device=kinds.device)
    for m in range(-k, k + 1):
        sources = (
            back if m < -s else near_back if m < 0 else near_back | plus if m == 0 else near_ahead if m <= s else ahead
        )
        out.narrow(dim - 1, k + m, size).logical_or_(sources)
    return out


def _fold(canvas: torch.Tensor, k: int, index: torch.Tensor, n: int) -> torch.Tensor:
    """Each map cell of the window ORs in its mirror images beyond the border (the reflection
    off it), read from the canvas padded by ``k``; cells off the map are False."""
    rows = _fold_rows(canvas, index[:, 0], k, n)
    return _fold_rows(rows.transpose(1, 2), index[:, 1], k, n).transpose(1, 2)


def _fold_rows(canvas: torch.Tensor, cell: torch.Tensor, k: int, n: int) -> torch.Tensor:
    """:func:`_fold` along rows: ``cell`` ``[B, S]`` is the map row of each window row (consecutive).
    Only the ``k`` map rows next to each border can receive an image (from ``k`` rows beyond it), so
    those 2k rows are read and OR-ed in; the rest is the canvas itself."""
    batch, size, width = cell.shape[0], cell.shape[1], canvas.shape[2]
    first = cell[:, :1]  # [B, 1]: the map row of window row 0
    near = torch.arange(k, device=cell.device)
    receiving = torch.cat((near, n - 1 - near))  # [2k] map rows next to the borders
    image = torch.cat((-1 - near, n + near))  # the mirror of each beyond its border
    row = receiving - first  # [B, 2k]: the window rows that receive, and the canvas rows they read
    local = image - first + k
    valid = (row >= 0) & (row < size) & (local >= 0) & (local < canvas.shape[1])
    band = canvas.gather(1, local.clamp(0, canvas.shape[1] - 1)[:, :, None].expand(-1, -1, width))
    out = torch.zeros(batch, size + 1, width, dtype=torch.bool, device=canvas.device)  # row S: the discarded
    out[:, :size] = canvas[:, k : k + size]
    into = torch.where(valid, row, size)[:, :, None].expand(-1, -1, width)
    out = out.scatter_reduce(1, into, band, "amax")[:, :size]
    return out & ((cell >= 0) & (cell < n))[:, :, None]
