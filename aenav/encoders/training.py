"""Train the stacked autoencoder as the paper's Table 3 says: NAdam, MSE, fixed epochs."""

from __future__ import annotations

import time
from dataclasses import dataclass

import torch
from torch import nn
from tqdm.auto import tqdm

from aenav.encoders.autoencoder import StackedAutoencoder
from aenav.encoders.config import AEConfig
from aenav.encoders.dataset import GridDataset

EVAL_BATCH = 4096


@dataclass
class TrainResult:
    model: StackedAutoencoder
    train_mse: list[float]
    test_mse: list[float]
    seconds: float
    samples_per_s: float


def make_update(model: nn.Module, optimiser: torch.optim.Optimizer):
    """One NAdam step on the MSE of a minibatch: the whole algorithm, shared with the benchmark."""

    def update(x: torch.Tensor) -> torch.Tensor:
        loss = nn.functional.mse_loss(model(x), x)
        optimiser.zero_grad(set_to_none=True)
        loss.backward()
        optimiser.step()
        return loss.detach()

    return update


def build_model(cfg: AEConfig) -> StackedAutoencoder:
    height, width = cfg.input_shape
    return StackedAutoencoder(height * width, cfg.hidden, cfg.code_size)


@torch.no_grad()
def mse(model: nn.Module, data: torch.Tensor, device: torch.device) -> float:
    """Mean squared reconstruction error over ``data`` (bool ``[n, D]``), in large batches."""
    total = 0.0
    for start in range(0, len(data), EVAL_BATCH):
        x = data[start : start + EVAL_BATCH].to(device).float()
        total += float(nn.functional.mse_loss(model(x), x, reduction="sum"))
    return total / data.numel()


def train_autoencoder(
    cfg: AEConfig, data: GridDataset, *, logger=None, device: str | torch.device = "cpu", progress: bool = True
) -> TrainResult:
    """``cfg.epochs`` epochs of shuffled minibatches; train and test MSE logged after each."""
    device = torch.device(device)
    torch.manual_seed(cfg.train_seed)
    model = build_model(cfg).to(device)
    update = make_update(model, torch.optim.NAdam(model.parameters(), lr=cfg.lr))
    generator = torch.Generator().manual_seed(cfg.train_seed)
    train = data.train.to(device)
    n, batch = len(train), cfg.batch_size
    train_curve, test_curve = [], []
    start = time.perf_counter()
    bar = tqdm(range(cfg.epochs), desc=f"ae={cfg.kind}", unit="epoch", disable=not progress)
    for epoch in bar:
        model.train()
        order = torch.randperm(n, generator=generator).to(device)
        running = torch.zeros((), device=device)
        for first in range(0, n, batch):
            x = train[order[first : first + batch]].float()
            running += update(x) * len(x)
        model.eval()
        train_curve.append(float(running) / n)
        test_curve.append(mse(model, data.test, device))
        bar.set_postfix(train_mse=f"{train_curve[-1]:.5f}", test_mse=f"{test_curve[-1]:.5f}")
        if logger is not None:
            logger.log_scalar("ae/train_mse", train_curve[-1], step=epoch + 1)
            logger.log_scalar("ae/test_mse", test_curve[-1], step=epoch + 1)
    seconds = time.perf_counter() - start
    return TrainResult(model.cpu().eval(), train_curve, test_curve, seconds, n * cfg.epochs / seconds)
