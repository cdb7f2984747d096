"""Users' maps: load a grid from a MovingAI ``.map``, a ``.npy`` array or a PNG, and
place it centred on the task's N×N grid with free padding.

Orientation follows TASK.md: ``grid[i, j]`` is row i ↔ y (row 0 at the bottom) and
column j ↔ x. Text maps and images are drawn top row first, so their rows are
flipped on loading: the map then looks in a plot with y up as it does in the file.
A ``.npy`` array is taken to be in TASK.md's orientation already.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import torch

MOVINGAI_BLOCKED = frozenset("@TOW")
"""MovingAI terrain letters that block: out of bounds (@, O), trees (T), water (W)."""
MOVINGAI_FREE = frozenset(".GS")


def load_map(path: str | Path) -> torch.Tensor:
    """Load an occupancy grid ``[H, W]`` (float 0/1) from ``.map``, ``.npy`` or ``.png``."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"map file not found: {path}")
    suffix = path.suffix.lower()
    if suffix == ".map":
        grid = _load_movingai(path)
    elif suffix == ".npy":
        try:
            array = np.load(path, allow_pickle=False)
        except Exception as err:
            raise ValueError(f"cannot read {path} as a .npy array: {err}") from err
        grid = validate_grid(array, name=str(path))
    elif suffix == ".png":
        grid = _load_png(path)
    else:
        raise ValueError(f"unsupported map format {suffix!r} for {path}: use .map, .npy or .png")
    return grid


def _load_movingai(path: Path) -> torch.Tensor:
    lines = path.read_text().splitlines()
    header: dict[str, str] = {}
    body_start = None
    for k, line in enumerate(lines):
        words = line.split()
        if words == ["map"]:
            body_start = k + 1
            break
        if len(words) == 2:
            header[words[0]] = words[1]
    try:
        height, width = int(header["height"]), int(header["width"])
    except (KeyError, ValueError) as err:
        raise ValueError(f"{path}: not a MovingAI map (missing height/width header)") from err
    if body_start is None:
        raise ValueError(f"{path}: not a MovingAI map (no 'map' line)")
    rows = [line.rstrip("\r\n") for line in lines[body_start : body_start + height]]
    if len(rows) != height or any(len(r) != width for r in rows):
        raise ValueError(f"{path}: expected {height} rows of {width} cells after the header")
    unknown = set("".join(rows)) - MOVINGAI_BLOCKED - MOVINGAI_FREE
    if unknown:
        raise ValueError(f"{path}: unknown MovingAI terrain {sorted(unknown)}")
    grid = [[1.0 if ch in MOVINGAI_BLOCKED else 0.0 for ch in row] for row in rows]
    return torch.tensor(grid[::-1])


def _load_png(path: Path) -> torch.Tensor:
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(path) as image:
            gray = np.asarray(image.convert("L"), dtype=np.float32) / 255.0
    except (UnidentifiedImageError, OSError) as err:
        raise ValueError(f"cannot read {path} as a PNG image: {err}") from err
    return torch.from_numpy((gray[::-1] < 0.5).astype(np.float32))


def validate_grid(grid, *, name: str = "grid", size: int | None = None) -> torch.Tensor:
    """A 2-D float 0/1 grid, or a ``ValueError`` that names ``name`` and what is wrong."""
    try:
        array = torch.as_tensor(grid if torch.is_tensor(grid) else np.asarray(grid))
    except (TypeError, ValueError, RuntimeError) as err:
        raise ValueError(f"{name} is not a numeric grid: {err}") from err
    if array.dim() != 2:
        raise ValueError(f"{name} must be a 2-D grid, got shape {tuple(array.shape)}")
    if size is not None and tuple(array.shape) != (size, size):
        raise ValueError(f"{name} has shape {tuple(array.shape)}, expected ({size}, {size}) for grid_size={size}")
    if array.dtype.is_complex:
        raise ValueError(f"{name} has unsupported dtype {array.dtype}")
    array = array.float()
    if torch.isnan(array).any():
        raise ValueError(f"{name} contains NaN values")
    bad = (array != 0) & (array != 1)
    if bad.any():
        values = torch.unique(array[bad])[:5].tolist()
        raise ValueError(f"{name} must hold only 0 (free) and 1 (occupied), found {values}")
    return array.contiguous()


def as_grid_batch(maps, size: int, *, name: str = "maps") -> torch.Tensor:
    """``[M, N, N]`` float 0/1 from one grid, a stack of grids, or a sequence of grids."""
    if torch.is_tensor(maps) or isinstance(maps, np.ndarray):
        tensor = torch.as_tensor(maps)
        if tensor.dim() == 2:
            return validate_grid(tensor, name=name, size=size)[None]
        if tensor.dim() == 3:
            return torch.stack([validate_grid(g, name=f"{name}[{k}]", size=size) for k, g in enumerate(tensor)])
        raise ValueError(f"{name} must be [N, N] or [M, N, N], got shape {tuple(tensor.shape)}")
    if isinstance(maps, Sequence) and not isinstance(maps, (str, bytes)):
        if len(maps) == 0:
            raise ValueError(f"{name} is empty: give at least one grid")
        return torch.stack([validate_grid(g, name=f"{name}[{k}]", size=size) for k, g in enumerate(maps)])
    raise ValueError(f"{name} must be a tensor, an array or a list of grids, got {type(maps).__name__}")


def place_centered(grid, size: int, *, name: str = "map") -> torch.Tensor:
    """Put an ``[H, W]`` map in the middle of a free ``size×size`` grid (the map is not scaled)."""
    grid = validate_grid(grid, name=name)
    height, width = grid.shape
    if height > size or width > size:
        raise ValueError(f"{name} is {height}×{width}, larger than the {size}×{size} grid")
    top, left = (size - height) // 2, (size - width) // 2
    out = torch.zeros(size, size)
    out[top : top + height, left : left + width] = grid
    return out
