"""Random training maps with structure: the static walls of a map, on which the task then scatters
its K obstacle cells (static or moving) exactly as on the paper's maps.

The paper's maps (``scatter``) are K random cells and nothing else: a planner that sees 11×11 cells
never needs to route around anything larger. These generators draw what routing is about, at any N:

- ``clusters``: 2–6 discs and rectangles of obstacles, up to about a tenth of the map across;
- ``walls``: 2–4 long straight walls, each with a gap;
- ``rooms``: the map cut into 2×2 up to 7×7 rooms by full-length walls, a door 1–3 cells wide in
  every wall between two rooms (every room reachable);
- ``mazes``: corridors 2–4 cells wide (a binary-tree maze, flipped and transposed at random so
  that its long corridors lie along any side, with a few extra openings for loops);
- ``mixed``: each map one of the five above (``scatter`` included), uniformly.

Everything is batched over maps, drawn from the generator it is given (a seed reproduces the maps),
with no Python loop over maps. The MovingAI benchmark maps are test maps: nothing here reads them.
"""

from __future__ import annotations

import torch

MAP_KINDS = ("scatter", "clusters", "walls", "rooms", "mazes", "mixed")
"""``env.map_kind``: which generator draws a random map's walls (``scatter``: none, the paper's maps)."""
_DRAWN = ("scatter", "clusters", "walls", "rooms", "mazes")  # what ``mixed`` picks from


def draw_walls(kind: str, batch: int, n: int, *, generator: torch.Generator, device) -> torch.Tensor:
    """Walls ``[B, N, N]`` (bool) of ``batch`` random maps of ``kind``."""
    if kind not in MAP_KINDS:
        raise ValueError(f"map_kind={kind!r} is not a map generator: choose from {', '.join(MAP_KINDS)}")
    if kind == "mixed":
        pick = torch.randint(0, len(_DRAWN), (batch,), generator=generator, device=device)
        every = torch.stack([draw_walls(k, batch, n, generator=generator, device=device) for k in _DRAWN])
        return every[pick, torch.arange(batch, device=device)]
    if kind == "scatter":
        return torch.zeros(batch, n, n, dtype=torch.bool, device=device)
    return _DRAWERS[kind](batch, n, generator, device)


def _uniform(shape, low, high, generator, device) -> torch.Tensor:
    return low + (high - low) * torch.rand(shape, generator=generator, device=device)


def _ints(shape, low, high, generator, device) -> torch.Tensor:
    """Integers uniform in [low, high] (inclusive; ``low``, ``high`` tensors or numbers)."""
    return torch.floor(_uniform(shape, low, torch.as_tensor(high, device=device) + 1, generator, device)).long()


def _axes(n: int, device) -> tuple[torch.Tensor, torch.Tensor]:
    """Row and column indices ``[1, 1, N, 1]`` and ``[1, 1, 1, N]``, to broadcast against
    per-map, per-shape parameters ``[B, S, 1, 1]``."""
    ax = torch.arange(n, device=device)
    return ax.view(1, 1, n, 1), ax.view(1, 1, 1, n)


def _clusters(batch: int, n: int, generator, device) -> torch.Tensor:
    shapes = 6
    rows, cols = _axes(n, device)
    count = _ints((batch, 1), 2, shapes, generator, device)
    active = (torch.arange(shapes, device=device) < count)[..., None, None]
    ci, cj = (_ints((batch, shapes, 1, 1), 0, n - 1, generator, device) for _ in range(2))
    big = max(1, n // 10)
    radius = _uniform((batch, shapes, 1, 1), 1.0, big + 1.0, generator, device)
    half_h, half_w = (_ints((batch, shapes, 1, 1), 0, big, generator, device) for _ in range(2))
    disc = (rows - ci) ** 2 + (cols - cj) ** 2 <= radius**2
    rect = ((rows - ci).abs() <= half_h) & ((cols - cj).abs() <= half_w)
    is_disc = torch.rand((batch, shapes, 1, 1), generator=generator, device=device) < 0.5
    return (torch.where(is_disc, disc, rect) & active).any(1)


def _walls(batch: int, n: int, generator, device) -> torch.Tensor:
    walls = 4
    rows, cols = _axes(n, device)
    count = _ints((batch, 1), 2, walls, generator, device)
    active = (torch.arange(walls, device=device) < count)[..., None, None]
    shape = (batch, walls, 1, 1)
    at = _ints(shape, 1, n - 2, generator, device)  # the wall's row (horizontal) or column
    length = _ints(shape, max(1, (2 * n) // 5), max(1, (4 * n) // 5), generator, device)
    begin = _ints(shape, 0, n - length, generator, device)
    gap = max(2, n // 10)
    gap_at = begin + _ints(shape, 0, (length - gap).clamp(min=0), generator, device)
    horizontal = torch.rand(shape, generator=generator, device=device) < 0.5
    across, along = torch.where(horizontal, rows, cols), torch.where(horizontal, cols, rows)
    line = (across == at) & (along >= begin) & (along < begin + length)
    return (line & ~((along >= gap_at) & (along < gap_at + gap)) & active).any(1)


def _rooms(batch: int, n: int, generator, device) -> torch.Tensor:
    """Full-length walls at 1 to ⌊N/6⌋ columns and as many rows (rooms down to about 4 cells
    across at N = 40); each stretch of wall between two crossings (or a crossing and the border) has
    a door 1–3 cells wide, so every room opens onto each of its neighbours."""
    most = max(1, n // 6)  # walls per direction
    widest = max(1, n // 13)
    door = _ints((batch, 1), 1, widest, generator, device)
    walls = torch.zeros(batch, n, n, dtype=torch.bool, device=device)
    at = {}
    k = torch.arange(most, device=device)
    for axis in ("col", "row"):
        count = _ints((batch, 1), 1, most, generator, device)
        room = n / (count + 1)
        jitter = _uniform((batch, most), -0.2, 0.2, generator, device) * room
        pos = ((k + 1) * room + jitter).round().long().clamp(1, n - 2)  # evenly spaced, jittered
        at[axis] = torch.where(k < count, pos, n)  # n: no wall
    along = torch.arange(n, device=device)
    for axis, other in (("col", "row"), ("row", "col")):
        # The stretches of this axis's walls lie between the other axis's walls.
        cuts = at[other].sort(1).values  # [B, most], n where absent
        low = torch.cat([torch.zeros(batch, 1, dtype=torch.long, device=device), (cuts + 1).clamp(max=n)], 1)
        high = torch.cat([cuts, torch.full((batch, 1), n, dtype=torch.long, device=device)], 1)  # [B, most + 1]
        slack = (high - low - door).clamp(min=0)[:, None]  # [B, 1, stretch]
        start = low[:, None] + _ints((batch, most, most + 1), 0, slack, generator, device)  # [B, wall, stretch]
        end = torch.minimum(start + door[..., None], high[:, None])
        in_door = ((along >= start[..., None]) & (along < end[..., None])).any(2)  # [B, wall, along]
        line = at[axis][..., None] == along  # [B, wall, across]
        cells = (line[:, :, None, :] & ~in_door[..., None]).any(1)  # [B, along, across]
        walls |= cells if axis == "col" else cells.transpose(1, 2)
    return walls


def _mazes(batch: int, n: int, generator, device) -> torch.Tensor:
    """Binary-tree mazes: on a coarse grid of pitch p (a corridor p − 1 cells wide, a wall 1 cell,
    p = 3, 4 or 5 per map at N ≥ 20), each coarse cell opens north or east at random (north on the
    last column, east on the top row), which connects every corridor; 1 in 10 also opens the other
    way, for loops. Flipped and transposed at random, so the long corridors lie along any side."""
    pitches = (3, 4, 5) if n >= 20 else (3,)
    pick = torch.randint(0, len(pitches), (batch, 1, 1), generator=generator, device=device)
    walls = torch.zeros(batch, n, n, dtype=torch.bool, device=device)
    for k, pitch in enumerate(pitches):
        walls = torch.where(pick == k, _binary_tree(batch, n, pitch, generator, device), walls)
    flip_rows, flip_cols, transpose = (
        torch.rand(batch, 1, 1, generator=generator, device=device) < 0.5 for _ in range(3)
    )
    walls = torch.where(flip_rows, walls.flip(1), walls)
    walls = torch.where(flip_cols, walls.flip(2), walls)
    return torch.where(transpose, walls.transpose(1, 2), walls)


def _binary_tree(batch: int, n: int, pitch: int, generator, device) -> torch.Tensor:
    width, m = pitch - 1, n // pitch
    north = torch.rand(batch, m, m, generator=generator, device=device) < 0.5
    extra = torch.rand(batch, m, m, generator=generator, device=device) < 0.1
    a = torch.arange(m, device=device)
    top, right = (a == m - 1)[:, None], (a == m - 1)[None, :]
    open_north = ((north | extra) | right) & ~top
    open_east = ((~north | extra) | top) & ~right
    cell = torch.arange(n, device=device)
    coarse, within = torch.div(cell, pitch, rounding_mode="floor").clamp(max=m - 1), cell % pitch
    inside = cell < m * pitch  # the cells past the last coarse cell stay walls
    ci, cj, ri, rj = coarse[:, None], coarse[None, :], within[:, None], within[None, :]
    free = ((ri < width) & (rj < width))[None].expand(batch, n, n)
    free = free | (((ri == width) & (rj < width))[None] & open_north[:, ci, cj])
    free = free | (((rj == width) & (ri < width))[None] & open_east[:, ci, cj])
    return ~(free & (inside[:, None] & inside[None, :])[None])


_DRAWERS = {"clusters": _clusters, "walls": _walls, "rooms": _rooms, "mazes": _mazes}
