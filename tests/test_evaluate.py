"""Evaluation: counting, unreachable episodes, suites, the command."""

from __future__ import annotations

import json
import re

import pytest
import torch

from aenav.evaluate import main
from aenav.evaluation import compare, rollout
from aenav.evaluation.metrics import episode_metrics, latency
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


def test_walled_suite_moves_obstacles_over_generated_walls():
    suites = make_suites(["walled"])
    assert [s.name for s in suites] == ["rooms_0.5", "rooms_1", "mazes_0.5", "mazes_1"]
    for suite in suites:
        state = suite.task.reset(4)
        assert suite.task.config.moving and state.walls.flatten(1).any(1).all()
        assert (state.grid >= state.walls).all()  # the walls are in every grid, the obstacles over them


def test_policies_can_be_named_and_bad_names_are_refused(tmp_path):
    main(["--policy", "line=straight", "--suites", "static", "--episodes", "4", "--out", str(tmp_path)])
    assert set(json.loads((tmp_path / "eval.json").read_text())["suites"]["static"]) == {"line"}
    with pytest.raises(SystemExit, match="LABEL=SPEC"):  # a message, not a traceback
        main(["--policy", "=straight", "--episodes", "4", "--out", str(tmp_path)])


def test_a_spec_carries_constructor_options_in_its_name():
    from aenav.evaluation.policies import load_policy, split_policies

    specs = "astar,shield[lookahead=false]:predictive_tracked[depth=3,carry=false],x=shield_hull[track_bins=4]:straight"
    assert split_policies(specs) == ["astar", "shield[lookahead=false]:predictive_tracked[depth=3,carry=false]",
                                     "x=shield_hull[track_bins=4]:straight"]  # fmt: skip
    name, shield = load_policy(split_policies(specs)[1])
    assert name == "predictive_tracked[depth=3,carry=false]+shield[lookahead=false]"
    assert not shield.lookahead and shield.policy.history.depth == 3 and not shield.policy.history.carry
    assert load_policy("shield_hull[track_bins=4]:straight", track_bins=8)[1].history.track_bins == 4  # own wins
    assert load_policy("predictive_tracked[]")[0] == "predictive_tracked"


@pytest.mark.parametrize(
    ("spec", "message"),
    [("astar[depth=3]", "unexpected keyword argument 'depth'"), ("predictive_tracked[depth]", "KEY=VALUE"),
     ("predictive_tracked[depth=3", "right after a planner's or shield's name"),
     ("outputs/agent.pt[x=1]", "right after"), ("nosuch[x=1]", "options apply to a planner or a shield")],
)  # fmt: skip
def test_a_bad_option_is_refused_by_its_spec(tmp_path, spec, message):
    with pytest.raises(SystemExit, match=re.escape(message)):  # a message, not a traceback
        main(["--policy", f"straight,{spec}", "--suites", "static", "--episodes", "4", "--out", str(tmp_path)])
    assert not (tmp_path / "eval.json").exists()


def test_a_stopped_evaluation_resumes_to_the_same_results(tmp_path, monkeypatch):
    args = ["--policy", "straight,astar", "--suites", "static,movingai", "--episodes", "6", "--latency-calls", "5"]
    main([*args, "--out", str(tmp_path / "whole")])
    whole = json.loads((tmp_path / "whole" / "eval.json").read_text())
    assert not (tmp_path / "whole" / "eval.partial.json").exists()  # removed once eval.json is written

    calls = {"n": 0}

    def stopping(*a, **k):  # the third (policy, suite) is interrupted
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return rollout(*a, **k)

    out = tmp_path / "stopped"
    monkeypatch.setattr(compare, "rollout", stopping)
    with pytest.raises(KeyboardInterrupt):
        main([*args, "--out", str(out)])
    saved = json.loads((out / "eval.partial.json").read_text())["results"]
    assert sum(len(by_policy) for by_policy in saved["suites"].values()) == 2 and not (out / "eval.json").exists()

    ran = []
    monkeypatch.setattr(
        compare, "rollout", lambda task, policy, *a, **k: ran.append(policy) or rollout(task, policy, *a, **k)
    )
    main([*args, "--out", str(out)])
    resumed = json.loads((out / "eval.json").read_text())
    assert len(ran) == 2 * 5 - 2  # two policies on five suites, less the two saved
    assert resumed["suites"] == whole["suites"]  # the same rates, in the same order
    assert set(resumed["latency"]) == {"straight", "astar"}


def test_redo_runs_again_only_the_matching_entries(tmp_path, monkeypatch):
    args = ["--policy", "straight,astar", "--suites", "static,movingai", "--episodes", "6", "--latency-calls", "5",
            "--out", str(tmp_path)]  # fmt: skip
    main(args)
    whole = json.loads((tmp_path / "eval.json").read_text())
    older = {k: v for k, v in whole.items() if k != "privileged"}  # written before eval.json named them
    (tmp_path / "eval.json").write_text(json.dumps(older))
    ran = []
    monkeypatch.setattr(
        compare, "rollout", lambda task, policy, *a, **k: ran.append(policy) or rollout(task, policy, *a, **k)
    )
    main([*args, "--redo", "astar/movingai/*"])
    redone = json.loads((tmp_path / "eval.json").read_text())
    assert len(ran) == 4 and {type(p).__name__ for p in ran} == {"AStarPlanner"}  # the four MovingAI maps, A* alone
    assert redone["suites"] == whole["suites"] and list(redone["latency"]) == ["straight", "astar"]
    assert redone["command"] == whole["command"]  # the command that makes the whole file from scratch
    assert redone["latency"]["straight"] == whole["latency"]["straight"]  # kept; astar's was timed again


@pytest.mark.parametrize(
    ("redo", "message"),
    [("astar", "POLICY/SUITE patterns"), ("nope/*", "matches no entry"), ("*/moving_*", "matches no entry")],
)
def test_a_bad_redo_is_refused_and_loses_nothing(tmp_path, redo, message):
    args = ["--policy", "straight", "--suites", "static", "--episodes", "4", "--latency-calls", "5",
            "--out", str(tmp_path)]  # fmt: skip
    with pytest.raises(SystemExit, match="does not exist"):
        main([*args, "--redo", "*/static"])
    main(args)
    before = (tmp_path / "eval.json").read_text()
    with pytest.raises(SystemExit, match=message):
        main([*args, "--redo", redo])
    with pytest.raises(SystemExit, match="written by this command"):
        main([*args[:-4], "--latency-calls", "6", "--out", str(tmp_path), "--redo", "*/static"])
    assert (tmp_path / "eval.json").read_text() == before and not (tmp_path / "eval.partial.json").exists()


def test_a_partial_evaluation_of_other_settings_is_refused(tmp_path):
    args = ["--policy", "straight", "--suites", "static", "--episodes", "4", "--out", str(tmp_path)]
    partial = tmp_path / "eval.partial.json"
    partial.write_text(json.dumps({"settings": {"episodes": 4}, "results": {}}))
    with pytest.raises(SystemExit, match=r"holds another evaluation's results \(policies None, not \['straight'\]\)"):
        main(args)
    partial.write_text("{not json")
    with pytest.raises(SystemExit, match="is not a partial evaluation"):
        main(args)
    assert partial.read_text() == "{not json" and not (tmp_path / "eval.json").exists()  # nothing overwritten


def test_latency_stops_timing_a_slow_batch_after_its_budget():
    """A batch call that takes long is timed a few times (three at least), not ``calls // 10`` times."""
    batches = []

    class Counting(StraightLine):
        def act(self, grid, position, target):
            batches.append(grid.shape[0])
            return super().act(grid, position, target)

    result = latency(Counting(), NavConfig(), calls=200, batch=64, batch_budget_s=0.0)
    assert batches.count(64) == 2 + 3  # two warm-up calls, then the three timed ones
    assert batches.count(1) == 5 + 200 and result["per_robot_at_64_us"] > 0
    batches.clear()
    latency(Counting(), NavConfig(), calls=200, batch=64, batch_budget_s=float("inf"))
    assert batches.count(64) == 2 + 20


def test_track_bins_sets_every_tracked_bound_of_a_spec_and_keeps_the_names():
    from aenav.evaluation.policies import load_policy

    for bins in (8, None):
        name, shield = load_policy("label=shield:predictive_tracked", track_bins=bins)
        assert name == "label" and shield.history.track_bins == bins and shield.policy.history.track_bins == bins
        assert load_policy("shield:astar", track_bins=bins)[0] == "astar+shield"  # not a space-time planner: kept
    bins = load_policy("shield:predictive_tracked")[1].history.track_bins  # the default, whatever it is
    assert load_policy("shield:predictive_tracked", track_bins=bins)[1].history.track_bins == bins


def test_a_bad_track_bins_names_it_and_the_flag_is_part_of_the_evaluation(tmp_path, capsys):
    args = ["--policy", "straight", "--suites", "static", "--episodes", "4", "--latency-calls", "5",
            "--out", str(tmp_path)]  # fmt: skip
    for bad in ("0", "x", "-1"):
        with pytest.raises(SystemExit):
            main([*args, "--track-bins", bad])
        assert f"--track-bins: a count ≥ 1 or none, got {bad!r}" in capsys.readouterr().err
    main([*args, "--track-bins", "none"])
    assert json.loads((tmp_path / "eval.json").read_text())["command"].endswith("--track-bins none")
    with pytest.raises(SystemExit, match="written by this command"):  # another bound is another evaluation
        main([*args, "--track-bins", "8", "--redo", "*/static"])
