"""Gaussian exploration whose std decays per finished episode: σ = σ0 · decay^n (Table 6)."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.data import Bounded
from torchrl.envs.utils import ExplorationType, exploration_type


class EpisodeDecayGaussian(TensorDictModuleBase):
    """Adds N(0, σ²) to ``action`` when exploring, clamped to the action spec.

    TorchRL's ``AdditiveGaussianModule`` anneals linearly in frames; the paper decays
    exponentially in episodes, so the training loop reports finished episodes through
    :meth:`set_episodes`. Deterministic evaluation (``ExplorationType.DETERMINISTIC``)
    adds nothing.
    """

    def __init__(self, spec: Bounded, std: float, decay: float) -> None:
        super().__init__()
        self.in_keys = self.out_keys = ["action"]
        self.spec, self.std0, self.decay = spec, std, decay
        self.register_buffer("episodes", torch.zeros((), dtype=torch.long))

    @property
    def std(self) -> float:
        return self.std0 * self.decay ** int(self.episodes)

    def set_episodes(self, episodes: int) -> None:
        self.episodes.fill_(episodes)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        if exploration_type() in (ExplorationType.DETERMINISTIC, ExplorationType.MODE, ExplorationType.MEAN):
            return tensordict
        action = tensordict.get("action")
        noisy = action + torch.randn_like(action) * self.std
        low, high = self.spec.space.low.to(action.device), self.spec.space.high.to(action.device)
        tensordict.set("action", torch.maximum(torch.minimum(noisy, high), low))
        return tensordict
