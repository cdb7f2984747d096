"""The exact segment-versus-occupied-cell test of TASK.md (step rule 4).

Each cell is a closed square. A segment meets an axis-aligned square iff they
overlap on the x axis, on the y axis, and on the segment's normal (the square's
corners are not all strictly on one side of the segment's line): the separating
axis theorem, exact and division-free. Only the few cells around the segment's
bounding box can be hit, so each robot tests a small fixed window, batched.
"""

from __future__ import annotations

import functools
import math

import torch

from aenav.task.window import cell_offsets, window_around


def window_size(step_size: float, cell_size: float) -> int:
    """Cells per axis that a segment of length ≤ ``step_size`` can touch, plus a margin."""
    return math.floor(step_size / cell_size) + 3


def segment_hits_grid(
    start: torch.Tensor,
    end: torch.Tensor,
    grid: torch.Tensor,
    cell_size: float,
    window: int,
    tolerance: float = 0.0,
    grid_index: torch.Tensor | None = None,
) -> torch.Tensor:
    """Whether segment ``start → end`` (``[B, 2]``, metres) meets an occupied cell of ``grid``.

    ``grid`` is ``[B, N, N]`` with row i ↔ y and column j ↔ x; cells outside the grid
    are free here (leaving the map is a rule of its own). ``window`` must cover the
    segment's extent (see :func:`window_size`). Computed in float64 so that the only
    slack is ``tolerance`` (metres), by which every square is inflated. ``grid_index`` ``[S]``
    tests segment s against ``grid[grid_index[s]]``, so that many candidate segments share
    one grid without copies of it (a safety filter's lookahead).
    """
    n, batch = grid.shape[-1], start.shape[0]
    p = start.double()
    q = end.double()
    lo = torch.minimum(p, q)
    hi = torch.maximum(p, q)
    # [B, 2, W]: candidate columns (x) and rows (y), from one before the box's first cell
    index = torch.floor(lo / cell_size).long()[:, :, None] + cell_offsets(window, -1, grid.device)
    edges = _edges(index, cell_size, tolerance)  # [B, 2, W, (low, high)]
    inside = index.clamp(0, n - 1)
    # Overlap on x (columns) and on y (rows), inside the grid (cells outside it are free): per axis
    # first, so that only the occupancy lookup and one mask span the W×W window.
    usable = (lo[:, :, None] <= edges[..., 1]) & (hi[:, :, None] >= edges[..., 0]) & (inside == index)  # [B, 2, W]
    rows, cols = inside[:, 1] * n, inside[:, 0]
    if grid_index is None:
        flat = rows[:, :, None] + cols[:, None, :]
        occupied = grid.reshape(batch, -1).gather(1, flat.reshape(batch, -1)).view(flat.shape)
    else:
        occupied = grid.reshape(-1)[(rows + grid_index[:, None] * (n * n))[:, :, None] + cols[:, None, :]]
    candidate = (occupied > 0.5) & (usable[:, 1, :, None] & usable[:, 0, None, :])
    # Overlap on the segment's normal, for the occupied cells that overlap the segment's box only.
    seg, r, c = candidate.nonzero().unbind(1)
    if seg.numel() == 0:  # no occupied cell near any segment (a free neighbourhood: most one-robot steps)
        return torch.zeros(batch, dtype=torch.bool, device=grid.device)
    square = edges[seg[:, None], _ZERO_ONE.to(grid.device), torch.stack((c, r), 1)]  # [S, (x, y), (low, high)]
    p = p[seg]
    hit = _crosses(p, q[seg] - p, square[:, 1], square[:, 0])
    return torch.zeros(batch, dtype=torch.bool, device=grid.device).index_fill_(0, seg[hit], True)


def fan_hits_grid(
    origin: torch.Tensor,
    ends: torch.Tensor,
    grid: torch.Tensor,
    cell_size: float,
    reach: int,
    tolerance: float = 0.0,
) -> torch.Tensor:
    """``[B, K]``: whether each segment ``origin[b] → ends[b, k]`` (``[B, 2]``, ``[B, K, 2]``, metres)
    meets an occupied cell of ``grid[b]``, by the rule of :func:`segment_hits_grid` (bit for bit).

    Many segments from one point (a route's candidate waypoints) share their cells: one pass over
    the occupied cells of the box around all of a robot's segments tests each against every segment,
    so the work follows the obstacles there, not K windows of cells. Every end must lie within
    ``reach`` cells of the origin's cell along each axis, the inflated squares included (a
    ``(2·reach + 1)``-cell window around the origin holds every cell that can be met).
    """
    side = 2 * reach + 1
    batch, count = ends.shape[:2]
    origin_cell = torch.floor(origin / cell_size).long()  # (j, i)
    # The occupied cells of the window that lie in the box around the robot's segments (per axis).
    both = torch.cat((origin[:, None], ends), 1).double()
    first = torch.floor((both.amin(1) - tolerance) / cell_size).long() - 1 - origin_cell + reach  # [B, 2]
    last = torch.floor((both.amax(1) + tolerance) / cell_size).long() + 1 - origin_cell + reach
    offsets = cell_offsets(side, 0, grid.device)
    box = (offsets >= first[:, :, None]) & (offsets <= last[:, :, None])  # [B, 2, S]: columns, rows
    near = window_around(grid, origin, side, cell_size, outside=0.0) > 0.5  # beyond the map: free
    robot, r, c = (near & box[:, 1, :, None] & box[:, 0, None, :]).nonzero().unbind(1)
    # The squares' low and high x (columns) and y (rows), [P, K, 2], as segment_hits_grid computes them.
    cols, rows = (_edges(origin_cell[robot, axis] + cell - reach, cell_size, tolerance)[:, None].expand(-1, count, 2)
                  for axis, cell in ((0, c), (1, r)))  # fmt: skip
    p = origin.double()[robot][:, None].expand(-1, count, 2)  # [P, K, 2]
    q = ends.double()[robot]
    lo, hi = torch.minimum(p, q), torch.maximum(p, q)
    overlap = (lo[..., 0] <= cols[..., 1]) & (hi[..., 0] >= cols[..., 0])
    overlap &= (lo[..., 1] <= rows[..., 1]) & (hi[..., 1] >= rows[..., 0])
    hit = overlap & _crosses(p, q - p, rows, cols)
    return torch.zeros(batch, count, device=grid.device).index_add_(0, robot, hit.float()) > 0


def _edges(cells: torch.Tensor, cell_size: float, tolerance: float) -> torch.Tensor:
    """``[..., 2]``: the low and high edge of each of ``cells`` (indices), inflated by ``tolerance``
    (``cells · size − tolerance``, ``(cells + 1) · size + tolerance``, in float64)."""
    ends = (cells[..., None] + _ZERO_ONE.to(cells.device)).double() * cell_size
    return ends + _inflation(cells.device, tolerance)


@functools.lru_cache(maxsize=16)
def _inflation(device: torch.device, tolerance: float) -> torch.Tensor:
    """(−tolerance, +tolerance) in float64, made once per device and tolerance (a one-robot step is a few dozen
    small ops; never written to)."""
    with torch.inference_mode(False):  # a plain tensor, whatever mode first asks for it
        return _LOW_HIGH_SIGN.to(device) * tolerance


def _crosses(p: torch.Tensor, d: torch.Tensor, rows: torch.Tensor, cols: torch.Tensor) -> torch.Tensor:
    """Overlap on the segment's normal: the line through ``p`` along ``d`` (``[..., 2]``) has the
    square (low and high y ``rows``, x ``cols``, ``[..., 2]``) on neither side strictly.
    s(c) = dx·(c_y − p_y) − dy·(c_x − p_x) is a row term minus a column term, so its min / max over
    the four corners come from per-row and per-column extremes."""
    row_terms = d[..., 0, None] * (rows - p[..., 1, None])
    col_terms = d[..., 1, None] * (cols - p[..., 0, None])
    s_min = row_terms.amin(-1) - col_terms.amax(-1)
    s_max = row_terms.amax(-1) - col_terms.amin(-1)
    return (s_min <= 0) & (s_max >= 0)


_ZERO_ONE = torch.tensor([0, 1])
"""The axes (x, y) of a square's edges, and the offsets of its low and high edge from its cell index."""
_LOW_HIGH_SIGN = torch.tensor([-1.0, 1.0], dtype=torch.float64)
