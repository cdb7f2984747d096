"""Reading what an older aenav saved: run configs and policy files from before the ``obs`` group
(``ae`` named the observation too) and from before the action moved to ``env``."""

from __future__ import annotations

import copy

import pytest
from omegaconf import OmegaConf

from aenav.compat import migrate
from aenav.config import TrainConfig
from aenav.encoders.config import AEConfig, ObsConfig, migrate_features


def old_ae(kind: str, **changes) -> dict:
    """An ``ae`` section as the old ``AEConfig`` wrote it (every field, the observation's among them)."""
    return {"kind": kind, "grid_size": 40, "patch_size": 15, "hidden": [100], "code_size": 10, "n_maps": 100_000,
            "test_fraction": 0.2, "data_seed": 0, "epochs": 100, "lr": 1e-4, "batch_size": 32, "train_seed": 0,
            "pose": "absolute", "history": 1, "visits": False, "checkpoint": None, "cache_dir": "checkpoints/ae",
            "threads": 2, **changes}  # fmt: skip


CASES = {
    "none": (old_ae("none", grid_size=10), {"kind": "raw", "pose": "absolute", "history": 1, "visits": False}, None),
    "local": (old_ae("local", patch_size=11, pose="relative", history=2, visits=True),
              {"kind": "local", "pose": "relative", "history": 2, "visits": True, "patch_size": 11}, None),
    "paper": (old_ae("paper"), {"kind": "paper", "pose": "absolute", "history": 1, "visits": False}, "paper"),
    "ego": (old_ae("ego", hidden=[256], code_size=32),
            {"kind": "ego", "pose": "absolute", "history": 1, "visits": False, "patch_size": 15}, "ego"),
}  # fmt: skip


@pytest.mark.parametrize("kind", list(CASES))
def test_old_ae_sections_split_into_obs_and_ae(kind):
    ae, expected_obs, ae_kind = CASES[kind]
    config = {"env": {"grid_size": ae["grid_size"]}, "ae": copy.deepcopy(ae)}
    migrated = migrate_features(config)
    assert migrated["obs"] == expected_obs
    ObsConfig(**migrated["obs"])  # a valid observation
    if ae_kind is None:  # no autoencoder was used: only the settings that are not the model's stay
        assert migrated["ae"] == {"grid_size": ae["grid_size"], "cache_dir": "checkpoints/ae", "threads": 2}
    else:  # the autoencoder keeps everything but the observation's fields
        assert migrated["ae"] == {k: v for k, v in ae.items() if k not in ("pose", "history", "visits")}
        assert AEConfig(**migrated["ae"]).kind == ae_kind
    once = copy.deepcopy(migrated)
    assert migrate_features(migrated) == once  # idempotent


@pytest.mark.parametrize("kind", list(CASES))
def test_a_migrated_run_config_is_a_valid_train_config(kind):
    """What resuming an old training checkpoint does with its config (``aenav/train.py``)."""
    ae, expected_obs, _ = CASES[kind]
    old = {"env": {"grid_size": ae["grid_size"]}, "ae": copy.deepcopy(ae),
           "agent": {"name": "td3", "action": "vector", "reward": "progress", "step_cost": 0.1}}  # fmt: skip
    config = migrate(old)
    assert migrate(copy.deepcopy(config)) == config  # idempotent, both steps
    run = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(TrainConfig), config))
    assert run.obs == ObsConfig(**expected_obs)
    assert (run.env.action, run.env.reward, run.env.step_cost) == ("vector", "progress", 0.1)
    assert run.ae.grid_size == ae["grid_size"]


def test_new_configs_pass_unchanged():
    config = {"env": {"grid_size": 40}, "obs": {"kind": "local", "visits": True}, "ae": {"kind": "paper"}}
    assert migrate_features(copy.deepcopy(config)) == config
    assert migrate_features({"env": {}}) == {"env": {}}  # nothing to migrate (no ae section)
