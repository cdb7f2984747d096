"""The obstacle forecaster: its inputs, its supervision, its checkpoint, its training command."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace

import pytest
import torch

from aenav.forecast import ForecastConfig, ForecastNet, forecast_inputs, load_forecaster, save_forecaster
from aenav.forecast.data import obstacle_sequences, windows
from aenav.forecast.training import evaluate, train_forecaster

TINY = ForecastConfig(channels=4, dilations=[1, 2], sequences=4, sequence_steps=12, refresh_every=5, updates=40,
                      batch_size=4, eval_sequences=2)  # fmt: skip


@pytest.mark.parametrize(
    "override, key",
    [({"channels": 0}, "forecast.channels"), ({"dilations": []}, "forecast.dilations"),
     ({"dilations": [1, 0]}, "forecast.dilations"), ({"lr": -1.0}, "forecast.lr"),
     ({"v_max_low": 2.0}, "forecast.v_max_low"), ({"map_kind": "caves"}, "forecast.map_kind"),
     ({"sequence_steps": 3}, "forecast.sequence_steps")],
)  # fmt: skip
def test_bad_values_are_named(override, key):
    with pytest.raises(ValueError, match=key.replace(".", r"\.")):
        ForecastConfig(**override)


def test_inputs_hide_the_grids_before_the_episode():
    frames = torch.ones(2, 4, 5, 5)
    x = forecast_inputs(frames, torch.tensor([2, 9]))
    assert x.shape == (2, 9, 5, 5)
    assert x[0, :2].sum() == 0 and (x[0, 2:4] == 1).all()  # robot 0 saw its last two grids only
    assert (x[1, :4] == 1).all()
    assert x[0, 4:8, 0, 0].tolist() == [0, 0, 1, 1] and x[1, 4:8, 0, 0].tolist() == [1, 1, 1, 1]
    assert (x[:, 8] == 1).all()


def test_windows_pair_the_past_with_the_grids_that_followed():
    config = replace(TINY, depth=3, horizon=2)
    seq = obstacle_sequences(config, 1.0, seed=5)
    x, y = windows(seq, config, torch.tensor([1, 2]), torch.tensor([0, 6]))
    assert torch.equal(y[0], seq[1, 1:3]) and torch.equal(y[1], seq[2, 7:9])
    assert torch.equal(x[1, :3], seq[2, 4:7])
    assert x[0, :2].sum() == 0 and torch.equal(x[0, 2], seq[1, 0])  # only the first grid is seen


def test_sequences_follow_the_task_and_reproduce_by_seed():
    a, b = obstacle_sequences(TINY, 1.0, seed=3), obstacle_sequences(TINY, 1.0, seed=3)
    assert torch.equal(a, b) and not torch.equal(a, obstacle_sequences(TINY, 1.0, seed=4))
    assert a.shape == (4, 13, 40, 40)
    assert not torch.equal(a[:, 0], a[:, -1])  # the obstacles move
    assert (a.flatten(2).sum(-1) <= 99).all()


def test_training_lowers_the_held_out_loss_and_the_checkpoint_round_trips(tmp_path):
    config = replace(TINY, updates=150, lr=1e-2, lr_final=1e-2)  # enough updates to call it training
    torch.manual_seed(config.seed)  # the initial weights train_forecaster starts from
    before = evaluate(ForecastNet(config), config)
    net, metrics = train_forecaster(config)
    after = {k: v for k, v in metrics.items() if k.startswith("bce")}
    assert after.keys() == before.keys() and all(after[k] < before[k] for k in before)
    path = save_forecaster(net, tmp_path / "forecast.pt", metrics)
    assert not list(tmp_path.glob("*.partial"))
    loaded = load_forecaster(tmp_path)
    assert loaded.config == config and loaded.metrics == metrics
    x = forecast_inputs(torch.rand(2, config.depth, 40, 40).round(), torch.tensor([3, 8]))
    assert torch.equal(loaded(x), net(x))
    assert path.name == "forecast.pt"


def test_loading_something_else_says_what_it_is(tmp_path):
    with pytest.raises(FileNotFoundError, match="no forecaster"):
        load_forecaster(tmp_path)
    torch.save({"actor": 1}, tmp_path / "forecast.pt")
    with pytest.raises(ValueError, match="not an aenav forecaster"):
        load_forecaster(tmp_path / "forecast.pt")


def _train(tmp_path, *overrides):
    return subprocess.run(
        [sys.executable, "-m", "aenav.forecast.train", "forecast.channels=4", "forecast.dilations=[1,2]",
         "forecast.sequences=4", "forecast.sequence_steps=12", "forecast.refresh_every=5", "forecast.updates=10",
         "forecast.batch_size=4", "forecast.eval_sequences=2", f"hydra.run.dir={tmp_path / 'run'}", *overrides],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip


def test_train_command_writes_the_forecaster_its_metrics_and_csv(tmp_path):
    done = _train(tmp_path)
    assert done.returncode == 0, done.stderr
    run = tmp_path / "run"
    metrics = json.loads((run / "metrics.json").read_text())
    assert metrics["updates"] == 10 and "bce_v1_k3" in metrics
    assert load_forecaster(run).metrics == metrics
    assert list(run.glob("csv/**/bce.csv"))


def test_train_command_names_a_misspelt_key(tmp_path):
    done = _train(tmp_path, "forecast.chanels=3")
    assert done.returncode != 0 and "forecast.chanels" in done.stderr
    assert not (tmp_path / "run" / "forecast.pt").exists()
