"""The quality report's arithmetic, and the AE training command end to end."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
import torch

from aenav.encoders.autoencoder import StackedAutoencoder
from aenav.encoders.dataset import GridDataset
from aenav.encoders.quality import format_report, quality_report


class IdentityCode(StackedAutoencoder):
    """The code is the grid itself and the decoder is the identity: a perfect reconstruction,
    and the obstacle count is the sum of the code (a linear fit gives R² = 1)."""

    def __init__(self, cells: int) -> None:
        super().__init__(cells, [4], 2)
        self.decoder = torch.nn.Identity()

    def encode(self, x):
        return x


def test_report_baselines_and_perfect_reconstruction():
    gen = torch.Generator().manual_seed(0)
    data = GridDataset(
        train=torch.rand(500, 100, generator=gen) < 0.1, test=torch.rand(200, 100, generator=gen) < 0.1, shape=(10, 10)
    )
    report = quality_report(IdentityCode(100), data)
    x = data.test.float()
    assert report["mse"] == 0.0
    assert report["mse_all_zeros"] == pytest.approx(float(x.mean()))
    density = x.mean(1, keepdim=True)
    assert report["mse_own_density"] == pytest.approx(float(((x - density) ** 2).mean()))
    assert report["at_0.5"]["iou"] == 1.0 and report["at_best"]["precision"] == 1.0
    assert report["count_r2_from_code"] == pytest.approx(1.0)
    assert "test MSE" in format_report(report, "identity")


def run_train(tmp_path, *overrides):
    return subprocess.run(
        [sys.executable, "-m", "aenav.encoders.train", "ae.n_maps=1000", "ae.epochs=2", "ae.batch_size=100",
         f"hydra.run.dir={tmp_path / 'run'}", f"ae.cache_dir={tmp_path / 'cache'}", *overrides],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip


def test_train_command_writes_checkpoint_report_and_csv(tmp_path):
    done = run_train(tmp_path)
    assert done.returncode == 0, done.stderr
    run = tmp_path / "run"
    assert (run / "ae.pt").is_file() and list((tmp_path / "cache").glob("paper-40-*.pt"))
    report = json.loads((run / "ae_quality.json").read_text())
    assert len(report["test_mse_curve"]) == 2
    assert "MSE of predicting all zeros" in done.stdout
    test_csv = next(run.glob("csv/**/test_mse.csv")).read_text().strip().splitlines()
    assert len(test_csv) == 2


def test_train_command_with_wandb_offline(tmp_path):
    done = run_train(tmp_path, "logger=wandb", "ae=ego", "ae.patch_size=5", "ae.code_size=4", "ae.hidden=[16]")
    assert done.returncode == 0, done.stderr
    assert list((tmp_path / "run").glob("wandb/offline-run-*"))


def test_train_command_refuses_ae_none(tmp_path):
    """The raw observations are obs=raw|local: there is no ae=none to train, and Hydra says which there are."""
    done = run_train(tmp_path, "ae=none")
    assert done.returncode != 0 and "Could not find 'ae/none'" in done.stderr
    assert "Traceback" not in done.stderr and "\tego\n\tpaper" in done.stderr
