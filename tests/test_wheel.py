"""The package as a user installs it: ``pip wheel .``, a fresh venv (torch==2.13.0 first), and the
commands run from a folder outside the checkout. Slow (an install): ``pytest -m "not wheel"`` skips it."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.wheel


def run(command: list[str], cwd: Path, **env: str) -> subprocess.CompletedProcess:
    environment = {k: v for k, v in os.environ.items() if not k.startswith(("AENAV_", "PYTHON"))}
    done = subprocess.run(command, cwd=cwd, capture_output=True, text=True, timeout=900,
                          env={**environment, "WANDB_MODE": "offline", **env})  # fmt: skip
    return done


def checked(command: list[str], cwd: Path, **env: str) -> str:
    done = run(command, cwd, **env)
    assert done.returncode == 0, f"{' '.join(command)}\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
    return done.stdout


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> tuple[Path, Path]:
    """(the venv's bin folder, a working folder outside the checkout) with the built wheel installed."""
    tmp = tmp_path_factory.mktemp("wheel")
    # Built from a copy: an in-tree build would leave build/ and *.egg-info in the checkout.
    ignored = shutil.ignore_patterns(".git", ".venv", "build", "dist", "*.egg-info", "outputs", "multirun", "sota_runs",
                                     "checkpoints", "__pycache__", ".*_cache")  # fmt: skip
    shutil.copytree(ROOT, tmp / "src", symlinks=True, ignore=ignored)
    checked([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "-w", str(tmp / "dist"), str(tmp / "src")],
            tmp)  # fmt: skip
    (wheel,) = (tmp / "dist").glob("aenav-*.whl")
    checked([sys.executable, "-m", "venv", str(tmp / "venv")], tmp)
    pip = [str(tmp / "venv" / "bin" / "python"), "-m", "pip", "install", "--quiet"]
    checked([*pip, "torch==2.13.0"], tmp)
    checked([*pip, "-c", str(ROOT / "constraints.txt"), str(wheel)], tmp)
    work = tmp / "work"
    work.mkdir()
    return tmp / "venv" / "bin", work


def test_wheel_carries_the_configs_and_no_checkout_paths(installed):
    bin_dir, work = installed
    out = checked([str(bin_dir / "python"), "-c", "import aenav, aenav.config as c, aenav.artifacts as a; "
                   "print(aenav.__file__); print(c.CONF_DIR); print(a.sota_runs())"], work)  # fmt: skip
    package, conf, sota = out.split()
    assert str(ROOT) not in package and Path(conf, "train.yaml").is_file() and sota == "None"


def test_train_evaluate_plan_and_policy_from_another_folder(installed):
    bin_dir, work = installed
    aenav = str(bin_dir / "aenav")
    checked([aenav, "train", "experiment=quick", "obs=raw", "env=grid10", "train.total_frames=256",
             "train.eval_every=256", "train.eval_episodes=8", "agent.init_random_frames=64", "logger=none",
             "progress=false", "hydra.run.dir=run"], work)  # fmt: skip
    assert (work / "run" / "agent.pt").is_file()
    out = checked([aenav, "evaluate", "--policy", "run/agent.pt,straight", "--suites", "static", "--episodes", "8",
                   "--out", "eval", "--threads", "1"], work)  # fmt: skip
    assert "run" in out and (work / "eval" / "eval.json").is_file()
    (work / "room.map").write_text((ROOT / "tests" / "data" / "room-32-32-4.map").read_text())
    plan = ["plan", "--checkpoint", "astar", "--map", "room.map", "--start", "0.55,0.65", "--goal", "3.35,3.35"]
    checked([aenav, *plan], work)
    act = (
        "import aenav, torch; p = aenav.Policy.load('run'); "
        "print(p.act(torch.zeros(1, 10, 10), torch.tensor([[1.0, 1.0]]), torch.tensor([[3.0, 3.0]])))"
    )
    checked([str(bin_dir / "python"), "-c", act], work)


def test_missing_artefacts_fail_with_a_message(installed):
    bin_dir, work = installed
    done = run([str(bin_dir / "aenav"), "evaluate", "--policy", "sota_runs/navigation/final/static/seed0/agent.pt",
                "--episodes", "4"], work)  # fmt: skip
    assert done.returncode != 0 and "Traceback" not in done.stderr
    assert "neither a planner" in done.stderr
    # The default run reads the paper's autoencoder, which an installed wheel does not carry.
    done = run([str(bin_dir / "aenav"), "train", "logger=none", "progress=false", "hydra.run.dir=ae_run"], work)
    assert done.returncode != 0 and "Traceback" not in done.stderr
    assert "no autoencoder checkpoint" in done.stderr and "aenav train-ae ae=paper" in done.stderr
