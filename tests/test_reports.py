"""The navigation report is made from run dirs alone, and the committed one is up to date."""

from __future__ import annotations

import json

import pytest

from aenav.reports import navigation


def fake_run(path, successes, seconds, eval_success=None):
    path.mkdir(parents=True)
    (path / ".hydra").mkdir()
    (path / ".hydra" / "overrides.yaml").write_text("- experiment=local_td3\n- agent.gamma=0.9\n- seed=0\n")
    evaluations = [
        {"frames": 1000 * (k + 1), "seconds": s, "success": v, "collision": 1 - v, "out_of_map": 0.0,
         "truncated": 0.0}
        for k, (v, s) in enumerate(zip(successes, seconds, strict=True))
    ]  # fmt: skip
    metrics = {"final_eval": evaluations[-1], "evaluations": evaluations, "frames": 1000 * len(successes),
               "seconds": seconds[-1]}  # fmt: skip
    (path / "metrics.json").write_text(json.dumps(metrics))
    if eval_success is not None:
        m = {"success": eval_success, "collision": 1 - eval_success, "out_of_map": 0.0, "truncated": 0.0,
             "path_ratio_median": 1.01, "unreachable": 0, "episodes": 10}  # fmt: skip
        (path / "eval.json").write_text(json.dumps({"suites": {"static": {path.name: m}}}))


def test_report_tables_come_from_the_run_dirs(tmp_path):
    fake_run(tmp_path / "ablation" / "1_row" / "seed0", [0.5, 0.95], [60, 120])
    fake_run(tmp_path / "ablation" / "1_row" / "seed1", [0.7, 0.85], [60, 120])
    fake_run(tmp_path / "final" / "static" / "seed0", [0.9, 0.99], [60, 120], eval_success=0.99)
    fake_run(tmp_path / "final" / "static" / "seed1", [0.8, 0.97], [60, 120], eval_success=0.97)
    baselines = {"suites": {"static": {"astar": {"success": 0.999, "collision": 0.001, "out_of_map": 0.0,
                                                  "truncated": 0.0, "path_ratio_median": 1.0}}}}  # fmt: skip
    (tmp_path / "baselines.json").write_text(json.dumps(baselines))
    text = navigation.render(tmp_path, tmp_path / "baselines.json")
    assert "| 1_row | `agent.gamma=0.9` | 2 | 2,000 |" in text
    assert "90.0% (85.0%–95.0%)" in text  # final success, mean (min–max) over seeds
    assert "2.0, – min" in text  # time to 90 %: seed 0 at 120 s, seed 1 never
    assert "| static | **static** | 2 | 98.0% (97.0%–99.0%)" in text
    assert "| static | astar | – | 99.9%" in text
    assert "worst seed 97.0% against ≥ 98%: **not met**" in text


def test_committed_navigation_report_is_what_the_runs_give():
    if not (navigation.ROOT / "README.md").is_file():
        pytest.skip("no committed navigation runs")
    assert (navigation.ROOT / "README.md").read_text() == navigation.render()
