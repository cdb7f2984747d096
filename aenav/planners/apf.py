"""An artificial potential field (Khatib 1986, cited by the paper's introduction).

Heading = direction of the attractive force towards the target plus the repulsive
forces of the occupied cells within ``influence`` metres (measured to each cell's
square). Batched over robots; the cells near each robot are read from a fixed window.
Known to stall in local minima: it is a baseline, not a planner that finds paths.
The defaults (influence 0.15 m, gain 0.002) were the best of a 3×2 sweep on 300 random
static maps of seed 123, which no evaluation suite uses.
"""

from __future__ import annotations

import math

import torch

from aenav.task.window import window_around


class PotentialField:
    name = "apf"

    def __init__(self, map_size: float = 4.0, influence: float = 0.15, gain: float = 0.002) -> None:
        self.map_size, self.influence, self.gain = map_size, influence, gain

    def reset(self, batch_size: int | None = None) -> None:
        """Stateless."""

    def keep(self, mask: torch.Tensor) -> None:
        """Stateless: nothing to drop when finished robots leave the batch."""

    @torch.inference_mode()
    def act(self, grid: torch.Tensor, position: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        n = grid.shape[-1]
        cell = self.map_size / n
        radius = math.ceil(self.influence / cell) + 1
        occupied = window_around(grid, position, 2 * radius + 1, cell, outside=0.0) > 0.5  # [B, S, S]
        offsets = torch.arange(-radius, radius + 1, device=grid.device)
        ij = torch.floor(position / cell).long()  # (j, i)
        rows = ij[:, 1, None] + offsets
        cols = ij[:, 0, None] + offsets
        # Nearest point of each cell's square to the robot, and the distance to it.
        lo_x, lo_y = cols[:, None, :].float() * cell, rows[:, :, None].float() * cell
        near_x = torch.maximum(torch.minimum(position[:, 0, None, None], lo_x + cell), lo_x)
        near_y = torch.maximum(torch.minimum(position[:, 1, None, None], lo_y + cell), lo_y)
        dx, dy = torch.broadcast_tensors(position[:, 0, None, None] - near_x, position[:, 1, None, None] - near_y)
        away = torch.stack((dx, dy), -1)  # [B, rows, cols, 2]
        rho = away.norm(dim=-1).clamp_min(1e-3)
        strength = torch.where(
            occupied & (rho < self.influence), self.gain * (1 / rho - 1 / self.influence) / rho**2, 0.0
        )
        repulsive = (strength[..., None] * away / rho[..., None]).flatten(1, 2).sum(1)
        attractive = target - position
        attractive = attractive / attractive.norm(dim=-1, keepdim=True).clamp_min(1e-6)
        force = attractive + repulsive
        return torch.atan2(force[:, 1], force[:, 0])
