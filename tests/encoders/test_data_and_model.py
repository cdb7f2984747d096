"""Autoencoder data (the env's own sampler), egocentric patches and the model."""

from __future__ import annotations

import torch

from aenav.encoders.autoencoder import StackedAutoencoder
from aenav.encoders.config import AEConfig
from aenav.encoders.dataset import make_dataset
from aenav.encoders.training import build_model, train_autoencoder
from aenav.task.window import egocentric_patch


def test_map_dataset_is_compact_reproducible_and_split():
    cfg = AEConfig(n_maps=3000, data_seed=1)
    a, b = make_dataset(cfg), make_dataset(cfg)
    c = make_dataset(AEConfig(n_maps=3000, data_seed=2))
    assert a.train.dtype == torch.bool and a.train.shape == (2400, 1600) and a.test.shape == (600, 1600)
    assert torch.equal(a.train, b.train) and torch.equal(a.test, b.test)
    assert not torch.equal(a.train, c.train)
    counts = torch.cat([a.train, a.test]).sum(1)
    assert counts.min() >= 1 and counts.max() <= 99  # TASK.md's K range at N = 40


def test_patch_dataset_marks_the_border_and_a_free_centre():
    cfg = AEConfig(kind="ego", patch_size=7, n_maps=2000)
    data = make_dataset(cfg)
    assert data.train.shape == (1600, 49)
    centre = 49 // 2
    assert not data.train[:, centre].any()  # the robot starts in a free cell
    assert (data.train[data.train_outside]).all()  # every cell beyond the border is occupied
    assert data.train_outside.any()


def test_egocentric_patch_orientation_and_border():
    grid = torch.zeros(1, 10, 10)
    grid[0, 6, 5] = 1.0  # the cell just above the robot's cell (5, 5)
    patch = egocentric_patch(grid, torch.tensor([[0.55, 0.55]]), 3, 0.1)[0]
    assert patch.tolist() == [[0, 0, 0], [0, 0, 0], [0, 1, 0]]  # row 2 = +y
    corner = egocentric_patch(grid, torch.tensor([[0.05, 0.05]]), 3, 0.1)[0]
    assert corner.tolist() == [[1, 1, 1], [1, 0, 0], [1, 0, 0]]


def test_paper_model_shapes():
    model = build_model(AEConfig())
    x = torch.zeros(5, 1600)
    assert model.encode(x).shape == (5, 10) and model(x).shape == (5, 1600)
    sizes = [m.out_features for m in model.modules() if isinstance(m, torch.nn.Linear)]
    assert sizes == [100, 10, 100, 1600]


def test_a_few_steps_lower_the_loss_on_a_fixed_batch():
    torch.manual_seed(0)
    model = StackedAutoencoder(1600, [100], 10)
    x = (torch.rand(64, 1600) < 0.05).float()
    optimiser = torch.optim.NAdam(model.parameters(), lr=1e-3)
    losses = []
    for _ in range(10):
        loss = torch.nn.functional.mse_loss(model(x), x)
        losses.append(loss.item())
        optimiser.zero_grad()
        loss.backward()
        optimiser.step()
    assert losses[-1] < losses[0]


def test_training_logs_one_point_per_epoch():
    cfg = AEConfig(n_maps=500, epochs=3, batch_size=64)
    seen = []

    class Logger:
        def log_scalar(self, name, value, step=None):
            seen.append((name, step))

    result = train_autoencoder(cfg, make_dataset(cfg), logger=Logger(), progress=False)
    assert len(result.train_mse) == len(result.test_mse) == 3
    assert ("ae/test_mse", 3) in seen and ("ae/train_mse", 1) in seen
