"""Autoencoder data, drawn by the task's own samplers (no second copy of the rules).

Maps (or egocentric patches) are held as bool ``[n, H·W]``: 100k 40×40 maps take
160 MB and are turned into float one minibatch at a time.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from aenav.encoders.config import AEConfig
from aenav.task import NavConfig, NavTask
from aenav.task.obstacles import cells_to_grid, sample_obstacle_cells
from aenav.task.window import egocentric_patch

CHUNK = 8192


@dataclass
class GridDataset:
    """Train / test grids, flattened, bool."""

    train: torch.Tensor  # [n_train, H·W] bool
    test: torch.Tensor  # [n_test, H·W] bool
    shape: tuple[int, int]
    train_outside: torch.Tensor | None = None  # egocentric patches: cells beyond the map's border
    test_outside: torch.Tensor | None = None


def random_maps(n: int, config: NavConfig, generator: torch.Generator) -> torch.Tensor:
    """``n`` random maps ``[n, N²]`` bool from the env's obstacle sampler, in chunks."""
    chunks = []
    for start in range(0, n, CHUNK):
        size = min(CHUNK, n - start)
        cells, active = sample_obstacle_cells(size, config.grid_size, config.k_min, config.k_max, generator=generator)
        chunks.append(cells_to_grid(cells, active, config.grid_size).flatten(1).bool())
    return torch.cat(chunks)


def random_patches(n: int, config: NavConfig, patch_size: int, seed: int) -> tuple[torch.Tensor, torch.Tensor]:
    """``n`` egocentric patches ``[n, P²]`` bool around robots placed as the env places them,
    and which of their cells lie beyond the border (those are 1 by rule, not obstacles)."""
    task = NavTask(config, seed=seed)
    patches, outside = [], []
    for start in range(0, n, CHUNK):
        state = task.reset(min(CHUNK, n - start))
        patches.append(egocentric_patch(state.grid, state.position, patch_size, config.cell_size).flatten(1).bool())
        empty = torch.zeros_like(state.grid)
        outside.append(egocentric_patch(empty, state.position, patch_size, config.cell_size).flatten(1).bool())
    return torch.cat(patches), torch.cat(outside)


def make_dataset(cfg: AEConfig, nav: NavConfig | None = None) -> GridDataset:
    """The dataset of ``cfg`` (kind, size, seed), split ``1 - test_fraction`` / ``test_fraction``."""
    nav = nav if nav is not None else NavConfig(grid_size=cfg.grid_size)
    if nav.grid_size != cfg.grid_size:
        raise ValueError(f"ae.grid_size={cfg.grid_size} does not match env grid_size={nav.grid_size}")
    n_test = round(cfg.n_maps * cfg.test_fraction)
    if cfg.kind == "paper":
        data = random_maps(cfg.n_maps, nav, torch.Generator().manual_seed(cfg.data_seed))
        return GridDataset(train=data[n_test:], test=data[:n_test], shape=cfg.input_shape)
    data, outside = random_patches(cfg.n_maps, nav, cfg.patch_size, cfg.data_seed)
    return GridDataset(
        train=data[n_test:], test=data[:n_test], shape=cfg.input_shape,
        train_outside=outside[n_test:], test_outside=outside[:n_test],
    )  # fmt: skip
