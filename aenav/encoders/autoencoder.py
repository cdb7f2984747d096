"""The stacked autoencoder of the paper's Table 2, with sizes from config."""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import torch
from torch import nn


def _mlp(sizes: Sequence[int], last_activation: bool) -> nn.Sequential:
    layers: list[nn.Module] = []
    for k, (a, b) in enumerate(itertools.pairwise(sizes)):
        layers.append(nn.Linear(a, b))
        if k < len(sizes) - 2 or last_activation:
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


class StackedAutoencoder(nn.Module):
    """``input → hidden… → code → …hidden → input``, ReLU everywhere but the output.

    The paper's configuration is ``StackedAutoencoder(1600, [100], 10)``: Dense 100 ReLU,
    Dense 10 ReLU (the code), Dense 100 ReLU, Dense 1600 linear. The code is the output of
    the code layer (the paper's text says "layer 3", which has 100 units; its Table 2
    and its 10-number feature vector say layer 2).
    """

    def __init__(self, input_dim: int, hidden: Sequence[int], code_size: int) -> None:
        super().__init__()
        self.input_dim, self.hidden, self.code_size = input_dim, list(hidden), code_size
        self.encoder = _mlp([input_dim, *hidden, code_size], last_activation=True)
        self.decoder = _mlp([code_size, *reversed(hidden), input_dim], last_activation=False)

    def encode(self, x: torch.Tensor) -> torch.Tensor:
        return self.encoder(x)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.decoder(self.encoder(x))
