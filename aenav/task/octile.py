"""The reference shortest paths of TASK.md's metrics, batched over maps.

8-connected moves between cell centres, octile costs (1 straight, √2 diagonal), no
corner cutting (a diagonal move needs both side cells free). The distance field from a
goal cell is relaxed Bellman–Ford style with tensor ops over a whole batch of maps (whole-grid
shifts, or raster sweeps over lines of cells for large batches), with no loop over maps or a
priority queue; it converges to exactly what A* finds for every start at once.
"""

from __future__ import annotations

import functools
import math

import torch

STRAIGHT = ((0, 1), (0, -1), (1, 0), (-1, 0))
DIAGONAL = ((1, 1), (1, -1), (-1, 1), (-1, -1))
CHECK_EVERY = 8  # relaxation sweeps between convergence checks (each check syncs on a GPU)


def _shift(x: torch.Tensor, di: int, dj: int, fill: float) -> torch.Tensor:
    """``out[i, j] = x[i + di, j + dj]`` (``fill`` beyond the border)."""
    n = x.shape[-1]
    out = torch.full_like(x, fill)
    rows_out = slice(max(-di, 0), n - max(di, 0))
    rows_in = slice(max(di, 0), n - max(-di, 0))
    cols_out = slice(max(-dj, 0), n - max(dj, 0))
    cols_in = slice(max(dj, 0), n - max(-dj, 0))
    out[..., rows_out, cols_out] = x[..., rows_in, cols_in]
    return out


def distance_field(grid: torch.Tensor, goal: torch.Tensor, bound: torch.Tensor | None = None) -> torch.Tensor:
    """Octile path length (in cells) from every cell to ``goal`` ``[B]`` (flat cell index i·N + j);
    ``inf`` where the goal cannot be reached or the cell is occupied. ``grid`` is ``[B, N, N]``.
    ``bound`` (``[B, N, N]``): known upper bounds, such as the field of a grid that had more cells
    occupied, from which the relaxation starts (it then needs only as many sweeps as the new
    shortcuts are long); the result is the same.

    Both solvers below relax the same equations with the same float32 additions and stop at their
    unique fixed point, so they return the same bits; which is faster depends on the batch."""
    batch, n = grid.shape[0], grid.shape[-1]
    free = grid < 0.5
    dist = torch.full(grid.shape, math.inf, device=grid.device)
    dist.view(batch, -1)[torch.arange(batch, device=grid.device), goal] = 0.0
    if bound is not None:
        dist = torch.minimum(dist, bound)
    dist = torch.where(free, dist, math.inf)
    # A diagonal move from cell c to c + (di, dj) needs both side cells free.
    diagonal_ok = {
        (di, dj): _shift(free, di, 0, False) & _shift(free, 0, dj, False) & _shift(free, di, dj, False) & free
        for di, dj in DIAGONAL
    }
    if batch * n >= SWEEP_FROM:
        return _sweeping(dist, free, diagonal_ok)
    return _jacobi(dist, free, diagonal_ok)


def reachable_from(grid: torch.Tensor, cell: torch.Tensor) -> torch.Tensor:
    """Which cells ``[B, N²]`` (bool) an octile path on ``grid`` ``[B, N, N]`` joins to ``cell`` ``[B]``
    (flat index): exactly where :func:`distance_field` is finite, at a fraction of its cost (a
    diagonal move needs both side cells free, so octile paths join what 4-connected ones do)."""
    free = grid < 0.5
    labels, free = components(free).flatten(1), free.flatten(1)
    return (labels == labels.gather(1, cell[:, None])) & free & free.gather(1, cell[:, None])


def components(free: torch.Tensor) -> torch.Tensor:
    """A label ``[B, N, N]`` per cell, equal for 4-connected free cells of a map and for no others
    (a blocked cell is alone): hooking and pointer jumping over the whole batch at once
    (Shiloach–Vishkin), about log₂(N²) rounds of a few tensor ops, where a flood fill needs as many
    sweeps as the longest corridor is long."""
    shape = free.shape
    index = torch.arange(free.numel(), device=free.device).view(shape)
    right = free[..., :, :-1] & free[..., :, 1:]
    up = free[..., :-1, :] & free[..., 1:, :]
    u = torch.cat([index[..., :, :-1][right], index[..., :-1, :][up]])
    v = torch.cat([index[..., :, 1:][right], index[..., 1:, :][up]])
    parent = index.flatten()
    while True:
        pu, pv = parent[u], parent[v]
        if torch.equal(pu, pv):
            return parent.view(shape)
        parent = parent.scatter_reduce(0, torch.maximum(pu, pv), torch.minimum(pu, pv), reduce="amin")
        while True:  # every cell to its root: the next hooking joins roots only
            jumped = parent[parent]
            if torch.equal(jumped, parent):
                break
            parent = jumped


SWEEP_FROM = 1920
"""Rows × columns from which raster sweeps beat whole-grid sweeps (a one-off timing on this
project's 2-core CPU, one thread, 40×40 maps: the two were even near B = 48)."""


def _jacobi(dist: torch.Tensor, free: torch.Tensor, diagonal_ok: dict) -> torch.Tensor:
    """Whole-grid Bellman–Ford sweeps: every cell from its 8 neighbours at once, one cell of
    progress per sweep (best for small batches). The 8 neighbours are views into one inf-padded
    copy, relaxed in one stacked operation: a handful of tensor ops per sweep, since at small
    batches each op's fixed cost, not its arithmetic, is what a sweep costs. A barred move, and
    every move into a blocked cell, costs inf (the same sums, and the same minimum, as masking
    them after the addition: blocked cells start at inf and stay there)."""
    batch, n = dist.shape[0], dist.shape[-1]
    moves = STRAIGHT + DIAGONAL
    cost = torch.tensor([1.0] * len(STRAIGHT) + [math.sqrt(2.0)] * len(DIAGONAL), device=dist.device)
    cost = cost.to(dist.dtype).view(-1, 1, 1, 1)
    barred = torch.stack([~free] * len(STRAIGHT) + [~(diagonal_ok[move] & free) for move in DIAGONAL])
    cost = cost.masked_fill(barred, math.inf)  # [8, B, N, N]
    padded = torch.full((batch, n + 2, n + 2), math.inf, dtype=dist.dtype, device=dist.device)
    inner = padded[:, 1:-1, 1:-1]
    for sweep in range(n * n):
        inner.copy_(dist)
        neighbours = torch.stack([padded[:, 1 + di : n + 1 + di, 1 + dj : n + 1 + dj] for di, dj in moves])
        best = torch.minimum(dist, neighbours.add_(cost).amin(0))
        if sweep % CHECK_EVERY == 0 and torch.equal(best, dist):
            return best
        dist = best
    return dist


def _sweeping(dist: torch.Tensor, free: torch.Tensor, diagonal_ok: dict) -> torch.Tensor:
    """Raster sweeps (fast sweeping): each column from the one before, left to right and back,
    then each row, up and down, until nothing changes. A path monotone along an axis is found in
    one pass, so a few rounds replace the ~path-length whole-grid sweeps of :func:`_jacobi`."""
    batch, n = dist.shape[0], dist.shape[-1]

    def lines(x: torch.Tensor, kind: str) -> torch.Tensor:
        return x.permute(*((2, 0, 1) if kind == "col" else (1, 0, 2))).contiguous()

    blocked = {kind: lines(~free, kind) for kind in ("col", "row")}
    straight = {kind: torch.where(blocked[kind], math.inf, 1.0) for kind in ("col", "row")}

    def costs(kind: str, up: tuple[int, int], down: tuple[int, int]) -> tuple[torch.Tensor, ...]:
        """A pass's three move costs per cell, [line, B, cells]: inf where the move is barred or
        the cell blocked (the same sums and minima as masking after the addition)."""
        diagonal = (torch.where(blocked[kind] | lines(~diagonal_ok[move], kind), math.inf, math.sqrt(2.0))
                    for move in (up, down))  # fmt: skip
        return straight[kind], *diagonal

    passes = {
        # Column j from column j - 1 (moves with dj = -1), then from j + 1 (dj = +1).
        "col": (costs("col", (1, -1), (-1, -1)), costs("col", (1, 1), (-1, 1))),
        # Row i from row i - 1 (di = -1), then from i + 1 (di = +1).
        "row": (costs("row", (-1, 1), (-1, -1)), costs("row", (1, 1), (1, -1))),
    }
    # [line, B, cells + 2]: the sweep runs over lines; one inf cell pads each end of a line.
    cols = torch.full((n, batch, n + 2), math.inf, device=dist.device)
    rows = torch.full_like(cols, math.inf)
    cols[:, :, 1:-1] = dist.permute(2, 0, 1)
    scratch = torch.empty(batch, n, device=dist.device)
    for _ in range(n * n):
        before = cols[:, :, 1:-1].clone()
        forward, backward = passes["col"]
        _raster_pass(cols, *forward, scratch, reverse=False)
        _raster_pass(cols, *backward, scratch, reverse=True)
        rows[:, :, 1:-1] = cols[:, :, 1:-1].permute(2, 1, 0)
        forward, backward = passes["row"]
        _raster_pass(rows, *forward, scratch, reverse=False)
        _raster_pass(rows, *backward, scratch, reverse=True)
        cols[:, :, 1:-1] = rows[:, :, 1:-1].permute(2, 1, 0)
        if torch.equal(cols[:, :, 1:-1], before):
            break
    return cols[:, :, 1:-1].permute(1, 2, 0).contiguous()


def _raster_pass(x: torch.Tensor, straight: torch.Tensor, up: torch.Tensor, down: torch.Tensor,
                 scratch: torch.Tensor, *, reverse: bool) -> None:  # fmt: skip
    """Relax each line of ``x`` ``[L, B, M + 2]`` in place from the line before it in the sweep's
    direction: the straight move, and the diagonals to its cell + 1 and - 1, at the costs
    ``straight``, ``up`` and ``down`` ``[L, B, M]`` (inf where barred). Six ops a line, into
    ``scratch`` ``[B, M]`` and the line itself: at a large batch, each op's memory traffic is its cost."""
    length = x.shape[0]
    order, back = (range(length - 2, -1, -1), 1) if reverse else (range(1, length), -1)
    for t in order:
        prev, cur = x[t + back], x[t, :, 1:-1]
        best = torch.add(prev[:, 1:-1], straight[t], out=scratch)
        torch.minimum(best, cur, out=cur)
        torch.minimum(cur, torch.add(prev[:, 2:], up[t], out=scratch), out=cur)
        torch.minimum(cur, torch.add(prev[:, :-2], down[t], out=scratch), out=cur)


def cell_of(point: torch.Tensor, cell_size: float, grid_size: int) -> torch.Tensor:
    """Flat cell index i·N + j of points ``[B, 2]`` (x, y) inside the map (a search reads it per node: two
    ops, not four, past the floor)."""
    ij = torch.floor(point / cell_size).long().clamp(0, grid_size - 1)
    return (ij * _stride(grid_size, point.device)).sum(-1)


@functools.lru_cache(maxsize=16)
def _stride(grid_size: int, device: torch.device) -> torch.Tensor:
    """(1, N): a cell's (column, row) to its flat index, made once per size and device (never written to)."""
    with torch.inference_mode(False):
        return torch.tensor([1, grid_size], device=device)


def cell_centre(cell: torch.Tensor, cell_size: float, grid_size: int) -> torch.Tensor:
    i = torch.div(cell, grid_size, rounding_mode="floor")
    return torch.stack((cell % grid_size, i), dim=-1).float().add(0.5).mul(cell_size)


def reference_length(grid: torch.Tensor, start: torch.Tensor, target: torch.Tensor, cell_size: float) -> torch.Tensor:
    """TASK.md's reference shortest path (metres) from ``start`` to ``target`` ``[B, 2]``: the
    straight piece to the start cell's centre, the octile path between cell centres, and
    the straight piece from the target cell's centre. ``inf`` when unreachable."""
    n = grid.shape[-1]
    start_cell, target_cell = cell_of(start, cell_size, n), cell_of(target, cell_size, n)
    field = distance_field(grid, target_cell).flatten(1)
    between = field.gather(1, start_cell[:, None])[:, 0] * cell_size
    ends = (start - cell_centre(start_cell, cell_size, n)).norm(dim=-1)
    ends = ends + (target - cell_centre(target_cell, cell_size, n)).norm(dim=-1)
    return between + ends


SUCCESSOR_CELLS = 6400
"""Up to this many cells in the batch (``B·N²``), :func:`descend` first picks every cell's move at
once (:func:`successors`) and then walks those moves (two tensor ops a step: one robot's call is
some 40 ops, not 300); above it, it weighs the eight moves of the path's own cells step by step
(less work). A caller that keeps the moves of a field that does not change (the route's
``goal_moves``) walks them at any batch size."""


def _mover(field: torch.Tensor, grid: torch.Tensor):
    """The move rule of :func:`descend` on ``field`` and ``grid`` ``[B, N, N]``, on the grid padded with
    a blocked border (a move needs no bounds check): a function from cells ``[B, C]`` (padded flat
    indices) to the cell each moves to."""
    n = field.shape[-1]
    m, device = n + 2, field.device
    padded_field = torch.nn.functional.pad(field, (1, 1, 1, 1), value=math.inf).flatten(1)
    free = torch.nn.functional.pad(grid < 0.5, (1, 1, 1, 1), value=False).flatten(1)
    moves = torch.tensor(STRAIGHT + DIAGONAL, device=device)
    step = moves[:, 0] * m + moves[:, 1]  # [8] flat offsets in the padded grid
    # A diagonal move needs both side cells free; a straight one's "sides" are its own end.
    diagonal = (moves[:, 0] != 0) & (moves[:, 1] != 0)
    side_a, side_b = torch.where(diagonal, moves[:, 0] * m, step), torch.where(diagonal, moves[:, 1], step)
    cost = torch.tensor([1.0] * len(STRAIGHT) + [math.sqrt(2.0)] * len(DIAGONAL), device=device)

    def move(cell: torch.Tensor) -> torch.Tensor:
        here = padded_field.gather(1, cell).unsqueeze(-1)
        to = cell.unsqueeze(-1) + step  # [B, C, 8]
        flat = to.flatten(1)
        ok = free.gather(1, flat) & free.gather(1, (cell.unsqueeze(-1) + side_a).flatten(1))
        ok = (ok & free.gather(1, (cell.unsqueeze(-1) + side_b).flatten(1))).view_as(to)
        below = padded_field.gather(1, flat).view_as(to)
        # Staying first: a move must lead strictly lower to be taken; argmin takes the first minimum.
        candidates = torch.cat((here, below.masked_fill(~ok | (below + cost > here + 1e-4), math.inf)), -1)
        return torch.cat((cell.unsqueeze(-1), to), -1).gather(-1, candidates.argmin(-1, keepdim=True))[..., 0]

    return move


def successors(field: torch.Tensor, grid: torch.Tensor) -> torch.Tensor:
    """``[B, (N + 2)²]``: every cell's next cell down ``field`` on ``grid`` (``[B, N, N]``) by the move
    rule of :func:`descend`, as flat indices in the grid padded by one cell (the border stays put).
    Walking it is what :func:`descend` does; a field that does not change can keep it."""
    batch, n = field.shape[0], field.shape[-1]
    m, device = n + 2, field.device
    inner = ((torch.arange(n, device=device) + 1)[:, None] * m + torch.arange(n, device=device) + 1).flatten()
    table = torch.arange(m * m, device=device).repeat(batch, 1)
    table[:, inner] = _mover(field, grid)(inner.expand(batch, -1))
    return table


def descend(field: torch.Tensor, grid: torch.Tensor, start_cell: torch.Tensor, steps: int,
            moves: torch.Tensor | None = None, current: torch.Tensor | None = None) -> torch.Tensor:  # fmt: skip
    """The next ``steps`` cells ``[B, steps]`` (flat indices) of a shortest path from
    ``start_cell`` down ``field`` (moves as in :func:`distance_field`); the path stays
    at the goal once there, and at the start where no path exists. Each step weighs the eight
    moves at once: of the moves that realise the distance, the one to the lowest cell (ties:
    the first of ``STRAIGHT + DIAGONAL``). ``moves``: :func:`successors` of this field and grid,
    kept by the caller, where ``current`` ``[B]`` (None: everywhere) says they are (the other rows
    are weighed afresh); the path is the same."""
    batch, n = field.shape[0], field.shape[-1]
    m = n + 2
    cell = ((torch.div(start_cell, n, rounding_mode="floor") + 1) * m + start_cell % n + 1)[:, None]
    if moves is not None and current is not None and not current.any():
        moves = None  # none of them current (a large batch on moving maps)
    if moves is None and batch * n * n <= SUCCESSOR_CELLS:
        moves, current = successors(field, grid), None
    if moves is None:
        padded = _stepwise(_mover(field, grid), cell, steps)
    else:
        padded = _walk(moves, cell, steps)  # a stale row's moves are still indices into its own row
        stale = None if current is None else (~current).nonzero().squeeze(1)
        if stale is not None and stale.numel():
            padded[stale] = _stepwise(_mover(field[stale], grid[stale]), cell[stale], steps)
    return (torch.div(padded, m, rounding_mode="floor") - 1) * n + padded % m - 1


def _walk(moves: torch.Tensor, cell: torch.Tensor, steps: int) -> torch.Tensor:
    path = []
    for _ in range(steps):
        cell = moves.gather(1, cell)
        path.append(cell)
    return torch.cat(path, 1)


def _stepwise(move, cell: torch.Tensor, steps: int) -> torch.Tensor:
    path = []
    for _ in range(steps):
        cell = move(cell)
        path.append(cell)
    return torch.cat(path, 1)


def reference_path(grid: torch.Tensor, start: torch.Tensor, goal: torch.Tensor, cell: float) -> torch.Tensor:
    """The octile reference path (the one :func:`reference_length` measures) as points from the
    start through the cell centres to the goal (``[K, 2]``), for pictures."""
    n = grid.shape[-1]
    goal_cell, start_cell = cell_of(goal, cell, n), cell_of(start, cell, n)
    field = distance_field(grid[None], goal_cell)
    cells = descend(field, grid[None], start_cell, n * n // 2)[0]
    end = int((cells == goal_cell[0]).nonzero()[0]) if (cells == goal_cell[0]).any() else len(cells) - 1
    points = cell_centre(torch.cat([start_cell, cells[: end + 1]]), cell, n)
    return torch.cat([start, points[1:-1], goal])
