"""The simplest baseline: head straight at the target, blind to obstacles."""

from __future__ import annotations

import torch


class StraightLine:
    """Heading = atan2 of the target offset. Stateless; ``act`` follows the Policy API."""

    name = "straight"

    def reset(self, batch_size: int | None = None) -> None:
        """Nothing to forget: the heading depends on the current poses only."""

    def keep(self, mask: torch.Tensor) -> None:
        """Stateless: nothing to drop when finished robots leave the batch."""

    @torch.inference_mode()
    def act(self, grid: torch.Tensor, position: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        offset = target - position
        return torch.atan2(offset[..., 1], offset[..., 0])
