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
from aenav.forecast.training import evaluate, fresh_sequences, train_forecaster, training_seed

TINY = ForecastConfig(channels=4, dilations=[1, 2], sequences=4, sequence_steps=12, refresh_every=5, updates=40,
                      batch_size=4, eval_sequences=2)  # fmt: skip


@pytest.mark.parametrize(
    "override, key",
    [({"channels": 0}, "forecast.channels"), ({"dilations": []}, "forecast.dilations"),
     ({"dilations": [1, 0]}, "forecast.dilations"), ({"lr": -1.0}, "forecast.lr"),
     ({"v_max_low": 2.0}, "forecast.v_max_low"), ({"map_kind": "caves"}, "forecast.map_kind"),
     ({"sequence_steps": 3}, "forecast.sequence_steps"), ({"velocity_bank": 1}, "forecast.velocity_bank"),
     ({"velocity_bank": -2}, "forecast.velocity_bank"), ({"speed_mix": 0}, "forecast.speed_mix"),
     ({"speed_mix": 65}, "forecast.speed_mix"), ({"seed": -1}, "forecast.seed"), ({"seed": 2**20}, "forecast.seed"),
     ({"eval_seed": 3}, "forecast.eval_seed"), ({"seed": 1, "eval_seed": 2**32 + 7}, "forecast.eval_seed"),
     ({"sequences": 2048, "speed_mix": 1025}, "forecast.speed_mix")],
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


def test_motion_evidence_scores_an_obstacles_own_velocity():
    """One obstacle moving a column per step: at its cell now, the velocity (0, +1) has every older grid
    occupied where it would have been; a velocity that points elsewhere has none; grids from before the
    episode count for nothing."""
    config = replace(TINY, velocity_bank=9, grid_size=20)
    net = ForecastNet(config)
    frames = torch.zeros(1, config.depth, 20, 20)
    for t in range(config.depth):
        frames[0, t, 5, 3 + t] = 1.0
    evidence = net.motion_evidence(forecast_inputs(frames, torch.tensor([config.depth]))).view(9, 9, 20, 20)
    here = evidence[:, :, 5, 3 + config.depth - 1]  # [vy, vx] over linspace(-1, 1, 9)
    assert here[4, 8] == 1.0 and here[4, 0] == 0.0 and here[0, 4] == 0.0
    assert here.argmax() == 4 * 9 + 8
    alone = net.motion_evidence(forecast_inputs(frames, torch.tensor([1]))).view(9, 9, 20, 20)
    assert (alone == 0).all()  # the newest grid only: no older grid to test against
    assert net(forecast_inputs(frames, torch.tensor([3]))).shape == (1, config.horizon, 20, 20)
    with pytest.raises(ValueError, match=r"20×20 grids \(forecast\.grid_size\), got 40×40"):
        net(forecast_inputs(torch.zeros(1, config.depth, 40, 40), torch.tensor([3])))


def test_windows_pair_the_past_with_the_grids_that_followed():
    config = replace(TINY, depth=3, horizon=2)
    seq = obstacle_sequences(config, 1.0, seed=5)
    x, y = windows(seq, config, torch.tensor([1, 2]), torch.tensor([0, 6]))
    assert torch.equal(y[0], seq[1, 1:3]) and torch.equal(y[1], seq[2, 7:9])
    assert torch.equal(x[1, :3], seq[2, 4:7])
    assert x[0, :2].sum() == 0 and torch.equal(x[0, 2], seq[1, 0])  # only the first grid is seen


def test_a_batch_mixes_speeds_and_one_speed_is_the_committed_batch():
    """speed_mix=1 draws the one v_max and env seed the committed forecaster was trained on; more draws
    share the batch between speeds (the slow share moves less)."""
    one = fresh_sequences(TINY, 3, torch.Generator().manual_seed(0))
    v_max = TINY.v_max_low + torch.rand((), generator=torch.Generator().manual_seed(0)).item() * (
        TINY.v_max_high - TINY.v_max_low
    )
    assert training_seed(TINY, 3, 0) == 3  # seed 0's batch 3: the committed forecaster's seed
    assert torch.equal(one, obstacle_sequences(TINY, v_max, 3))
    mixed = fresh_sequences(replace(TINY, speed_mix=3, v_max_low=0.0), 0, torch.Generator().manual_seed(1))
    assert mixed.shape == one.shape  # 1 + 1 + 2 sequences: the last share takes the remainder
    assert not torch.equal(mixed, fresh_sequences(replace(TINY, speed_mix=3, v_max_low=0.0), 1,
                                                   torch.Generator().manual_seed(1)))  # fmt: skip


def test_every_share_of_every_batch_has_an_env_seed_of_its_own():
    """No training maps recur across batches or seeds, and none is the held-out sequences' seed."""
    seeds = [training_seed(replace(TINY, seed=s, speed_mix=4), r, k)
             for s in (0, 1, 2) for r in range(300) for k in range(4)]  # fmt: skip
    assert len(set(seeds)) == len(seeds) and TINY.eval_seed not in seeds


def test_sequences_follow_the_task_and_reproduce_by_seed():
    a, b = obstacle_sequences(TINY, 1.0, seed=3), obstacle_sequences(TINY, 1.0, seed=3)
    assert torch.equal(a, b) and not torch.equal(a, obstacle_sequences(TINY, 1.0, seed=4))
    assert a.shape == (4, 13, 40, 40)
    assert not torch.equal(a[:, 0], a[:, -1])  # the obstacles move
    assert (a.flatten(2).sum(-1) <= 99).all()


def test_training_lowers_the_held_out_loss_and_the_checkpoint_round_trips(tmp_path):
    config = replace(TINY, updates=150, lr=1e-2, lr_final=1e-2)  # enough updates to call it training
    torch.manual_seed(config.seed)  # the initial weights train_forecaster starts from
    before = {k: v for k, v in evaluate(ForecastNet(config), config).items() if k.startswith("bce")}
    net, metrics = train_forecaster(config)
    after = {k: v for k, v in metrics.items() if k.startswith("bce")}
    assert after.keys() == before.keys() and all(after[k] < before[k] for k in before)
    assert 0 <= metrics["recall10_v1_k1"] <= 1 and metrics["flagged10_v1_k1"] >= 0
    path = save_forecaster(net, tmp_path / "forecast.pt", metrics)
    assert [p.name for p in tmp_path.iterdir()] == ["forecast.pt"]  # written by rename: no temporary left
    loaded = load_forecaster(tmp_path)
    assert loaded.config == config and loaded.metrics == metrics
    x = forecast_inputs(torch.rand(2, config.depth, 40, 40).round(), torch.tensor([3, 8]))
    assert torch.equal(loaded(x), net(x))
    assert path.name == "forecast.pt"


def test_loading_something_else_says_what_it_is(tmp_path):
    with pytest.raises(FileNotFoundError, match="forecaster not found"):
        load_forecaster(tmp_path)
    torch.save({"actor": 1}, tmp_path / "forecast.pt")
    with pytest.raises(ValueError, match="not an aenav forecaster"):
        load_forecaster(tmp_path / "forecast.pt")
    (tmp_path / "forecast.pt").write_bytes(b"\x80half a file")
    with pytest.raises(ValueError, match="truncated or corrupt"):
        load_forecaster(tmp_path)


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


@pytest.mark.parametrize("velocity_bank", [0, 3])
def test_the_forecast_around_a_cell_is_the_whole_maps_cut_to_its_window(velocity_bank):
    """Unpadded convolutions on a window, its cells beyond the map zeroed, sum what the whole grid's
    padded ones sum (to float rounding): at corners, at borders and inside, whatever the history."""
    torch.manual_seed(0)
    config = replace(TINY, channels=6, dilations=[1, 2, 4], velocity_bank=velocity_bank, grid_size=20)
    net = ForecastNet(config).eval()
    frames = (torch.rand(5, config.depth, 20, 20) < 0.1).float()
    seen = torch.tensor([config.depth, 1, 3, config.depth, 2])
    centre = torch.tensor([[0, 0], [19, 7], [10, 19], [6, 6], [19, 19]])
    radius = 3
    window = net.probabilities_around(frames, seen, centre, radius)
    assert window.shape == (5, config.horizon, 7, 7)
    padded = torch.nn.functional.pad(net.probabilities(frames, seen), (radius,) * 4)  # 0 beyond the map
    for b, (r, c) in enumerate(centre.tolist()):
        expected = padded[b, :, r : r + 2 * radius + 1, c : c + 2 * radius + 1]
        torch.testing.assert_close(window[b], expected, rtol=0, atol=1e-6)
