"""Checkpoints: round trip, atomic writes, clear errors, matching by config."""

from __future__ import annotations

import pytest
import torch

from aenav.encoders.checkpoint import load_checkpoint, save_checkpoint
from aenav.encoders.config import AEConfig, ObsConfig
from aenav.encoders.provider import MissingAutoencoder, cache_path, resolve_autoencoder
from aenav.encoders.training import build_model
from aenav.task import NavConfig


@pytest.fixture
def saved(tmp_path):
    cfg = AEConfig(n_maps=100)
    torch.manual_seed(0)
    model = build_model(cfg)
    path = save_checkpoint(tmp_path / "ae.pt", model, cfg, {"mse": 0.1})
    return cfg, model, path


def test_round_trip_gives_identical_codes(saved):
    cfg, model, path = saved
    loaded = load_checkpoint(path)
    x = (torch.rand(16, 1600) < 0.05).float()
    assert torch.equal(loaded.model.encode(x), model.encode(x))
    assert loaded.config == cfg.identity() and loaded.metrics == {"mse": 0.1}
    assert [p.name for p in path.parent.iterdir()] == ["ae.pt"]  # no temporary file left


def test_missing_truncated_and_foreign_files(saved, tmp_path):
    _, _, path = saved
    with pytest.raises(FileNotFoundError, match="not found"):
        load_checkpoint(tmp_path / "nope.pt")
    truncated = tmp_path / "truncated.pt"
    truncated.write_bytes(path.read_bytes()[:1000])
    with pytest.raises(ValueError, match="truncated or corrupt"):
        load_checkpoint(truncated)
    foreign = tmp_path / "foreign.pt"
    torch.save({"weights": torch.zeros(3)}, foreign)
    with pytest.raises(ValueError, match="not an aenav autoencoder checkpoint"):
        load_checkpoint(foreign)


def test_mismatch_names_the_field(saved):
    cfg, _, path = saved
    loaded = load_checkpoint(path)
    with pytest.raises(ValueError, match="grid_size: checkpoint 40, env 20"):
        loaded.check_compatible(20, cfg)
    with pytest.raises(ValueError, match="kind: checkpoint 'paper', config 'ego'"):
        loaded.check_compatible(40, AEConfig(kind="ego"))
    with pytest.raises(ValueError, match="epochs: checkpoint 100, config 7"):
        loaded.check_matches(ae=AEConfig(n_maps=100, epochs=7))
    # What an observation feeds the encoder: the grid and the kind, whatever the training settings.
    loaded.check_input(40, "paper", 11)
    with pytest.raises(ValueError, match="grid_size: checkpoint 40, env 20"):
        loaded.check_input(20, "paper", 11)
    with pytest.raises(ValueError, match="kind: checkpoint 'paper', config 'ego'"):
        loaded.check_input(40, "ego", 15)


def test_ego_checkpoint_checks_the_patch_it_reads(tmp_path):
    cfg = AEConfig(kind="ego", patch_size=7, hidden=[16], code_size=4)
    path = save_checkpoint(tmp_path / "ae.pt", build_model(cfg), cfg, {})
    loaded = load_checkpoint(path)
    loaded.check_input(40, "ego", 7)
    loaded.check_compatible(40, cfg)
    with pytest.raises(ValueError, match="patch_size: checkpoint 7, config 9"):
        loaded.check_input(40, "ego", 9)


def test_resolve_without_a_checkpoint_says_how_to_make_one_and_trains_nothing(tmp_path, monkeypatch):
    monkeypatch.setenv("AENAV_SOTA_RUNS", str(tmp_path / "no_sota_runs"))
    cfg = AEConfig(n_maps=400, epochs=1, cache_dir=str(tmp_path / "cache"))
    monkeypatch.setattr("aenav.encoders.provider.train_and_save", lambda *a, **k: pytest.fail("must not train"))
    how = r"aenav train-ae ae=paper.*ae\.checkpoint=PATH.*ae\.train_missing=true"
    with pytest.raises(MissingAutoencoder, match=how):
        resolve_autoencoder(ObsConfig(), cfg, NavConfig(), tmp_path / "run")
    assert not (tmp_path / "cache").exists() and not (tmp_path / "run").exists()


def test_resolve_trains_once_then_reuses(tmp_path, monkeypatch):
    cfg = AEConfig(n_maps=400, epochs=1, batch_size=64, cache_dir=str(tmp_path / "cache"), train_missing=True)
    said = []
    first = resolve_autoencoder(ObsConfig(), cfg, NavConfig(), tmp_path / "run1", say=said.append)
    assert "training one now" in said[0] and cache_path(cfg).is_file()

    def no_training(*args, **kwargs):
        raise AssertionError("a matching checkpoint must not be retrained")

    monkeypatch.setattr("aenav.encoders.provider.train_and_save", no_training)
    said.clear()
    second = resolve_autoencoder(ObsConfig(), cfg, NavConfig(), tmp_path / "run2", say=said.append)
    assert "made by this ae config" in said[0]
    x = (torch.rand(4, 1600) < 0.05).float()
    assert torch.equal(first.model.encode(x), second.model.encode(x))
    # A different training config does not match the cached file: it would train anew.
    assert cache_path(AEConfig(n_maps=400, epochs=2, cache_dir=cfg.cache_dir)) != cache_path(cfg)


def test_named_checkpoint_of_the_wrong_grid_is_an_error(saved, tmp_path):
    _, _, path = saved
    cfg = AEConfig(grid_size=20, checkpoint=str(path))
    with pytest.raises(ValueError, match="grid_size"):
        resolve_autoencoder(ObsConfig(), cfg, NavConfig(grid_size=20), tmp_path)


def test_resolve_gives_nothing_for_raw_cells_and_refuses_the_wrong_autoencoder(tmp_path):
    cfg = AEConfig(checkpoint=str(tmp_path / "never_read.pt"))
    assert resolve_autoencoder(ObsConfig(kind="raw"), cfg, NavConfig(), tmp_path) is None
    assert resolve_autoencoder(ObsConfig(kind="local"), cfg, NavConfig(), tmp_path) is None
    with pytest.raises(ValueError, match="obs=ego reads the code of ae=ego, got ae=paper"):
        resolve_autoencoder(ObsConfig(kind="ego", patch_size=15), cfg, NavConfig(), tmp_path)


def test_bad_ae_config_values():
    for field, value in (("kind", "vae"), ("code_size", 0), ("patch_size", 4), ("test_fraction", 1.0), ("lr", 0.0)):
        with pytest.raises(ValueError, match=field):
            AEConfig(**{field: value, "kind": "ego"} if field != "kind" else {field: value})
    for kind in ("none", "local", "raw"):  # the raw observations have no autoencoder: they are obs=
        with pytest.raises(ValueError, match="obs=raw"):
            AEConfig(kind=kind)
