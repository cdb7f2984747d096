"""The replay buffer of ``train.py``: TorchRL's ``TensorDictReplayBuffer`` over the keys an update reads."""

from __future__ import annotations

import torch
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer

BUFFER_KEYS = ("observation", "action", ("next", "observation"), ("next", "reward"), ("next", "done"),
               ("next", "terminated"))  # fmt: skip
"""What a TD(0) update reads; the collector's other keys (counters, events) are not stored."""


def make_buffer(size: int, batch_size: int, device: str | torch.device = "cpu") -> TensorDictReplayBuffer:
    return TensorDictReplayBuffer(storage=LazyTensorStorage(size, device=device), batch_size=batch_size)
