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

import itertools
import math
from collections.abc import Sequence

import torch
import torch.nn.functional as F

_MOVES = tuple(itertools.product((-1, 0, 1), repeat=2))  # (rows, columns): one step's cell change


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
    bounds = tuple(_spread(sources, k, index, n) for k in horizons)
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
    sources = _sources(grids, (index == 0) | (index == n - 1))
    signs = []
    for axis in range(2):
        plus = torch.zeros_like(grids[-1])
        other = torch.zeros_like(grids[-1])
        for kinds, cells in sources.items():
            if kinds[axis] == "+":
                plus |= cells
            elif kinds[axis] == "-":
                other |= cells  # a negative chain
        minus = other.clone()
        rest = torch.zeros_like(grids[-1])
        for kinds, cells in sources.items():
            if kinds[axis] not in "+-":
                rest |= cells
        sign = torch.zeros(grids[-1].shape, dtype=torch.int8, device=grids[-1].device)
        sign[plus & ~minus & ~rest] = 1
        sign[minus & ~plus & ~rest] = -1
        signs.append(sign)
    return torch.stack(signs, 1)


def _sources(frames: list[torch.Tensor], edge: torch.Tensor) -> dict[tuple[str, str], torch.Tensor]:
    """Occupied cells by how each axis may move: ``+``/``-`` (that sign), ``s`` (under half a
    cell per step) or ``u`` (unknown), from every chain of cells the frames allow."""
    now = frames[-1]
    if len(frames) == 1:
        chains = [((None, None), (None, None), now)]
    elif len(frames) == 2:
        chains = [(d, (None, None), now & _shift(frames[0], d)) for d in _MOVES]
    else:
        chains = [
            (d, p, now & _shift(frames[1], d) & _shift(frames[0], (d[0] + p[0], d[1] + p[1])))
            for d in _MOVES
            for p in _MOVES
        ]
    on_edge = (edge[:, 0, :, None], edge[:, 1, None, :])  # [B, S, 1] rows, [B, 1, S] columns
    sources: dict[tuple[str, str], torch.Tensor] = {}
    for last, before, cells in chains:
        kinds = tuple(_kind(a, b) for a, b in zip(last, before, strict=True))
        stayed = [a == 0 for a in last]  # on a border cell, a reflection may hide there
        if not any(stayed):
            _merge(sources, kinds, cells)
            continue
        row_edge = on_edge[0] if stayed[0] else torch.zeros_like(on_edge[0])
        col_edge = on_edge[1] if stayed[1] else torch.zeros_like(on_edge[1])
        _merge(sources, kinds, cells & ~row_edge & ~col_edge)
        _merge(sources, ("u", kinds[1]), cells & row_edge & ~col_edge)
        _merge(sources, (kinds[0], "u"), cells & ~row_edge & col_edge)
        _merge(sources, ("u", "u"), cells & row_edge & col_edge)
    return sources


def _merge(into: dict, key, cells: torch.Tensor) -> None:
    """OR ``cells`` into ``into[key]``."""
    into[key] = into[key] | cells if key in into else cells


def _kind(last: int | None, before: int | None) -> str:
    """How one axis may move, given its last cell change and the one before (None: no frame)."""
    sign = last if last else before if last == 0 and before else None
    if sign is not None:
        return "+" if sign > 0 else "-"
    return "s" if last == 0 and before == 0 else "u"


def _spread(sources: dict[tuple[str, str], torch.Tensor], k: int, index: torch.Tensor, n: int) -> torch.Tensor:
    """Dilate each kind of source by its ``k``-step window, then fold beyond-border cells back."""
    s = math.ceil(k / 2)
    windows = {"+": (0, k), "-": (-k, 0), "s": (-s, s), "u": (-k, k)}
    merged: dict[tuple[tuple[int, int], tuple[int, int]], torch.Tensor] = {}
    for (row_kind, col_kind), cells in sources.items():
        _merge(merged, (windows[row_kind], windows[col_kind]), cells)
    first = next(iter(merged.values()))
    canvas = torch.zeros(first.shape[0], first.shape[1] + 2 * k, first.shape[2] + 2 * k, dtype=torch.bool,
                         device=first.device)  # fmt: skip
    for ((lo_i, hi_i), (lo_j, hi_j)), cells in merged.items():
        padded = F.pad(cells, (k + hi_j, k - lo_j, k + hi_i, k - lo_i))
        # out[c] = any source in [c − hi, c − lo]: an OR over a window shifted by the padding
        # (separable: along rows, then along columns).
        canvas |= _window_any(_window_any(padded, hi_i - lo_i + 1, 1), hi_j - lo_j + 1, 2)
    return _fold(canvas, k, index, n)


def _window_any(x: torch.Tensor, size: int, dim: int) -> torch.Tensor:
    """``out[i] = x[i] | … | x[i + size − 1]`` along ``dim`` (a stride-1 max-pool of bools)."""
    length = x.shape[dim] - size + 1
    out = x.narrow(dim, 0, length).clone()
    for offset in range(1, size):
        out |= x.narrow(dim, offset, length)
    return out


def _shift(grid: torch.Tensor, move: tuple[int, int]) -> torch.Tensor:
    """``out[i, j] = grid[i − di, j − dj]`` (False outside): where each cell's content goes by ``move``."""
    di, dj = move
    n = grid.shape[-1]
    out = torch.zeros_like(grid)
    out[:, max(di, 0) : n + min(di, 0), max(dj, 0) : n + min(dj, 0)] = grid[
        :, max(-di, 0) : n + min(-di, 0), max(-dj, 0) : n + min(-dj, 0)
    ]
    return out


def _fold(canvas: torch.Tensor, k: int, index: torch.Tensor, n: int) -> torch.Tensor:
    """Each map cell of the window ORs in its mirror images beyond the border (the reflection
    off it), read from the canvas padded by ``k``; cells off the map are False."""
    rows = _fold_rows(canvas, index[:, 0], k, n)
    return _fold_rows(rows.transpose(1, 2), index[:, 1], k, n).transpose(1, 2)


def _fold_rows(canvas: torch.Tensor, cell: torch.Tensor, k: int, n: int) -> torch.Tensor:
    """:func:`_fold` along rows: ``cell`` ``[B, S]`` is the map row of each window row."""
    out = torch.zeros(canvas.shape[0], cell.shape[1], canvas.shape[2], dtype=torch.bool, device=canvas.device)
    for image in (cell, -1 - cell, 2 * n - 1 - cell):  # itself, beyond the low border, beyond the high one
        local = image - cell[:, :1] + k  # its row in the padded canvas
        valid = (local >= 0) & (local < canvas.shape[1])
        rows = canvas.gather(1, local.clamp(0, canvas.shape[1] - 1)[:, :, None].expand(-1, -1, canvas.shape[2]))
        out |= rows & valid[:, :, None]
    return out & ((cell >= 0) & (cell < n))[:, :, None]
