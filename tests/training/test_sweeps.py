"""Multirun sweeps: basic, joblib (parallel, local) and submitit_local launchers."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

TINY = ["experiment=quick", "env=grid10", "obs=raw", "train.total_frames=640", "train.eval_every=640",
        "train.eval_episodes=8", "train.updates_per_batch=2", "train.threads=1", "progress=false"]  # fmt: skip


def sweep(tmp_path, *overrides):
    return subprocess.run(
        [sys.executable, "train.py", "-m", *TINY, f"hydra.sweep.dir={tmp_path}", "seed=0,1", *overrides],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip


def job_summaries(tmp_path):
    return [json.loads(p.read_text()) for p in sorted(tmp_path.glob("*/metrics.json"))]


@pytest.mark.parametrize("launcher", ["basic", "joblib", "submitit_local"])
def test_sweep_jobs_are_self_contained(tmp_path, launcher):
    extra = [f"hydra/launcher={launcher}"]
    if launcher == "joblib":
        extra.append("hydra.launcher.n_jobs=2")
    if launcher == "submitit_local":
        extra.append("hydra.launcher.timeout_min=10")
    done = sweep(tmp_path, *extra)
    assert done.returncode == 0, done.stderr[-3000:]
    summaries = job_summaries(tmp_path)
    assert len(summaries) == 2 and all(s["frames"] >= 640 for s in summaries)
    configs = sorted(p.read_text() for p in tmp_path.glob("*/.hydra/overrides.yaml"))
    assert "seed=0" in configs[0] and "seed=1" in configs[1]
