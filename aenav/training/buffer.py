"""The replay buffer of ``train.py``: TorchRL's ``TensorDictReplayBuffer`` over the keys an update
reads, its observations stored compactly and turned back into float32 only when sampled."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer
from torchrl.envs import Transform

from aenav.encoders.transforms import ObservationLayout

BUFFER_KEYS = ("observation", "action", ("next", "observation"), ("next", "reward"), ("next", "done"),
               ("next", "terminated"))  # fmt: skip
"""What a TD(0) update reads; the collector's other keys (counters, events) are not stored."""
OBSERVATIONS = ("observation", ("next", "observation"))
PARTS = ("observation_floats", "observation_cells", "observation_counts")


def _part(key, name: str):
    return (*key[:-1], name) if isinstance(key, tuple) else name


class CompactObservations(Transform):
    """A replay-buffer transform: stores each observation as its float features (float32), its 0/1
    cells (uint8) and its visit counts (uint8, k for k / cap), and rebuilds the float32 observation
    when a batch is sampled. Lossless: every stored batch is checked to decode to what it was."""

    def __init__(self, layout: ObservationLayout) -> None:
        super().__init__(in_keys=[], out_keys=[])
        self.layout = layout
        self.widths = (layout.floats, layout.cells, layout.counts)

    def encode(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        if obs.shape[-1] != sum(self.widths):
            raise ValueError(f"observation has {obs.shape[-1]} features, {self.layout} has {sum(self.widths)}")
        floats, cells, counts = obs.split(self.widths, dim=-1)
        return floats, cells.to(torch.uint8), (counts * self.layout.cap).round().to(torch.uint8)

    def decode(self, floats: torch.Tensor, cells: torch.Tensor, counts: torch.Tensor) -> torch.Tensor:
        return torch.cat([floats, cells.to(floats.dtype), counts.to(floats.dtype) / self.layout.cap], dim=-1)

    def _inv_call(self, tensordict: TensorDictBase) -> TensorDictBase:  # ReplayBuffer.extend
        out = tensordict.exclude(*OBSERVATIONS)
        for key in OBSERVATIONS:
            obs = tensordict.get(key)
            parts = self.encode(obs)
            if not torch.equal(self.decode(*parts), obs):
                raise ValueError(f"{key!r} does not fit {self.layout}: cells must be 0/1 and counts k / cap")
            for name, part in zip(PARTS, parts, strict=True):
                out.set(_part(key, name), part)
        return out

    def _call(self, tensordict: TensorDictBase) -> TensorDictBase:  # ReplayBuffer.sample
        for key in OBSERVATIONS:
            names = [_part(key, name) for name in PARTS]
            tensordict.set(key, self.decode(*(tensordict.get(n) for n in names)))
            tensordict = tensordict.exclude(*names)
        return tensordict

    # TorchRL's defaults map in_keys to out_keys one by one; this transform rewrites whole keys.
    def inv(self, tensordict: TensorDictBase) -> TensorDictBase:
        return self._inv_call(tensordict)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        return self._call(tensordict)


def make_buffer(size: int, batch_size: int, device: str | torch.device = "cpu",
                layout: ObservationLayout | None = None) -> TensorDictReplayBuffer:  # fmt: skip
    """``layout``: store observations compactly (see :class:`CompactObservations`); ``None``: as float32."""
    transform = None if layout is None else CompactObservations(layout)
    return TensorDictReplayBuffer(storage=LazyTensorStorage(size, device=device), batch_size=batch_size,
                                  transform=transform)  # fmt: skip
