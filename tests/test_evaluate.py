"""Evaluation: counting, unreachable episodes, suites, the command."""

from __future__ import annotations

import json

import pytest
import torch

from aenav.evaluate import main
from aenav.evaluation import rollout
from aenav.evaluation.metrics import episode_metrics
from aenav.evaluation.suites import make_suites
from aenav.planners import StraightLine
from aenav.task import NavConfig, NavTask


def test_outcomes_add_up_and_unreachable_is_excluded():
    grids = torch.zeros(2, 40, 40)
    grids[1, :, 20] = 1.0  # map 1: a full wall, half the episodes cannot reach their target
    task = NavTask(NavConfig(), maps=grids, seed=0)
    episodes = rollout(task, StraightLine(), 200)
    m = episode_metrics(episodes, task.config)
    assert sum(m[k] for k in ("success", "collision", "out_of_map", "truncated")) == pytest.approx(1.0)
    assert 0 < m["unreachable"] < 200
    # On the open map a straight line always arrives; the walled map's reachable episodes
    # are the ones on one side of the wall, where it arrives too.
    assert m["success"] == pytest.approx(1.0)


def test_suites_use_fresh_seeds_and_the_movingai_maps():
    names = [s.name for s in make_suites(["static", "moving", "movingai"])]
    assert names[:4] == ["static", "moving_0.25", "moving_0.5", "moving_1"]
    assert len([n for n in names if n.startswith("movingai/")]) == 4
    with pytest.raises(ValueError, match="unknown suite"):
        make_suites(["nope"])


def test_evaluate_command_writes_json_and_markdown(tmp_path):
    main(["--policy", "straight,astar", "--suites", "static,movingai", "--episodes", "8", "--out", str(tmp_path),
          "--latency-calls", "20"])  # fmt: skip
    results = json.loads((tmp_path / "eval.json").read_text())
    assert set(results["suites"]["static"]) == {"straight", "astar"}
    assert results["latency"]["astar"]["one_robot_p99_ms"] > 0
    assert "| static | astar |" in (tmp_path / "eval.md").read_text()


def test_speeds_suite_sweeps_v_max_from_static_up():
    suites = make_suites(["speeds"])
    assert [s.name for s in suites] == ["speed_0", "speed_0.25", "speed_0.5", "speed_0.75", "speed_1"]
    assert not suites[0].task.config.moving
    assert all(s.task.config.moving for s in suites[1:])
    assert [s.task.config.v_max for s in suites[1:]] == [0.25, 0.5, 0.75, 1.0]


def test_policies_can_be_named_and_bad_names_are_refused(tmp_path):
    main(["--policy", "line=straight", "--suites", "static", "--episodes", "4", "--out", str(tmp_path)])
    assert set(json.loads((tmp_path / "eval.json").read_text())["suites"]["static"]) == {"line"}
    with pytest.raises(SystemExit, match="LABEL=SPEC"):  # a message, not a traceback
        main(["--policy", "=straight", "--episodes", "4", "--out", str(tmp_path)])
