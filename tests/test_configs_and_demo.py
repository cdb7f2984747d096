"""The main job end to end, and the Hydra configs it composes."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from aenav.config import CONF_DIR, register_configs
from aenav.task import NavConfig

register_configs()


@pytest.mark.parametrize("env", ["grid10", "grid20", "grid40", "grid40_moving"])
def test_env_configs_compose_into_valid_navconfig(env):
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="demo", overrides=[f"env={env}"])
    nav = OmegaConf.to_object(cfg).env
    assert isinstance(nav, NavConfig)
    assert nav.grid_size == int(env[4:6])
    assert nav.moving == env.endswith("moving")


def test_misspelt_key_fails_at_compose_naming_the_key():
    with (
        initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"),
        pytest.raises(Exception, match="grid_sise"),
    ):
        compose(config_name="demo", overrides=["env.grid_sise=20"])


def test_wrong_type_fails_at_compose():
    with (
        initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"),
        pytest.raises(Exception, match="grid_size"),
    ):
        compose(config_name="demo", overrides=["env.grid_size=big"])


def run_demo(tmp_path: Path, *overrides: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "aenav.demo", "episodes=16", f"hydra.run.dir={tmp_path}", *overrides],
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_demo_writes_picture_and_summary(tmp_path):
    done = run_demo(tmp_path, "env=grid40_moving")
    assert done.returncode == 0, done.stderr
    line = done.stdout.splitlines()[0]
    for word in ("success", "collision", "out-of-map", "timeout"):
        assert word in line
    assert (tmp_path / "episodes.png").stat().st_size > 10_000
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert sum(summary[k] for k in ("success", "collision", "out_of_map", "truncated")) == pytest.approx(1.0)


def test_demo_rejects_impossible_value(tmp_path):
    done = run_demo(tmp_path, "env.goal_radius=-1")
    assert done.returncode != 0 and "goal_radius" in done.stderr


@pytest.mark.parametrize("ae, kind, code", [("paper", "paper", 10), ("ego", "ego", 32)])
def test_ae_configs_compose(ae, kind, code):
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="train_ae", overrides=[f"ae={ae}"])
    run = OmegaConf.to_object(cfg)
    assert run.ae.kind == kind and run.ae.grid_size == 40
    assert run.ae.code_size == code


@pytest.mark.parametrize("ae", ["none", "local"])
def test_the_raw_observations_are_no_autoencoders(ae):
    """``ae=none`` / ``ae=local`` became ``obs=raw`` / ``obs=local``: the ``ae`` group has only autoencoders."""
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        with pytest.raises(Exception, match=f"Could not find 'ae/{ae}'"):
            compose(config_name="train_ae", overrides=[f"ae={ae}"])
        with pytest.raises(Exception, match=f"Could not find 'ae/{ae}'"):
            compose(config_name="train", overrides=[f"ae={ae}"])


def test_ae_bad_override_names_the_key():
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"), pytest.raises(Exception, match="code_sise"):
        compose(config_name="train_ae", overrides=["ae.code_sise=3"])
