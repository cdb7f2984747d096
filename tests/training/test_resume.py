"""Checkpoints and resume: a real training process killed with SIGKILL goes on from its
last checkpoint with the saved counters and parameters."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import pytest
import torch

from aenav.training.checkpoint import load_training_state

RUN = ["experiment=quick", "env=grid10", "obs=raw", "train.total_frames=3200", "train.eval_every=3200",
       "train.checkpoint_every=320", "train.eval_episodes=8", "train.updates_per_batch=16", "train.threads=1",
       "progress=false"]  # fmt: skip


def checksum(state) -> float:
    return float(sum(v.double().sum() for v in state["loss"].values() if v.is_floating_point()))


def test_kill_minus_nine_then_resume(tmp_path):
    process = subprocess.Popen([sys.executable, "train.py", *RUN, f"hydra.run.dir={tmp_path}"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)  # fmt: skip
    checkpoint = tmp_path / "checkpoint.pt"
    deadline = time.time() + 300
    state = None
    while time.time() < deadline and process.poll() is None:
        if checkpoint.is_file():
            state = load_training_state(checkpoint)
            if state["progress"]["frames"] >= 960:
                break
        time.sleep(0.2)
    assert process.poll() is None, "training ended before it could be killed"
    process.send_signal(signal.SIGKILL)
    process.wait()
    state = load_training_state(checkpoint)  # the last complete checkpoint, never a half-written one
    frames = state["progress"]["frames"]
    assert frames < 3200 and not (tmp_path / "metrics.json").exists()
    done = subprocess.run([sys.executable, "train.py", f"resume={checkpoint}", "progress=false"],
                          capture_output=True, text=True, timeout=600)  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    line = next(x for x in done.stdout.splitlines() if x.startswith("resuming"))
    assert f": {frames} frames, {state['progress']['episodes']} episodes, {state['updates']} updates" in line
    assert f"parameter checksum {checksum(state):.6f}" in line
    summary = json.loads((tmp_path / "metrics.json").read_text())
    assert summary["frames"] >= 3200 and summary["updates"] > state["updates"]
    final = load_training_state(checkpoint)
    assert final["progress"]["frames"] == summary["frames"] and len(final["buffer"]["frames"]["_storage"]) > 0


def test_bad_checkpoint_is_a_clear_error(tmp_path):
    (tmp_path / "checkpoint.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(ValueError, match="truncated or corrupt"):
        load_training_state(tmp_path)
    with pytest.raises(FileNotFoundError):
        load_training_state(tmp_path / "missing.pt")


def test_resumed_run_takes_the_same_steps_as_an_uninterrupted_one(tmp_path):
    run = [*RUN, "train.total_frames=1280", "train.checkpoint_every=640", "train.eval_every=1280",
           "train.keep_checkpoints=true"]  # fmt: skip
    straight, resumed = tmp_path / "straight", tmp_path / "resumed"
    done = subprocess.run([sys.executable, "train.py", *run, f"hydra.run.dir={straight}"],
                          capture_output=True, text=True, timeout=600)  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    resumed.mkdir()
    (resumed / "checkpoint.pt").write_bytes((straight / "checkpoints" / "frames_000000640.pt").read_bytes())
    done = subprocess.run([sys.executable, "train.py", f"resume={resumed}", "progress=false"],
                          capture_output=True, text=True, timeout=600)  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    a, b = load_training_state(straight), load_training_state(resumed)
    assert a["progress"]["frames"] == b["progress"]["frames"] == 1280
    assert a["progress"]["episodes"] == b["progress"]["episodes"]
    for key, value in a["loss"].items():
        assert torch.equal(value, b["loss"][key]), key
    final = [json.loads((run / "metrics.json").read_text())["final_eval"] for run in (straight, resumed)]
    for evaluation in final:
        evaluation.pop("seconds")  # wall time: the only thing a resumed run may not repeat
    assert final[0] == final[1]
