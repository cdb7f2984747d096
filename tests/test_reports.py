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
    for name, success in (("astar", 0.999), ("straight+shield", 0.985), ("oracle", 1.0)):
        m = {"success": success, "collision": 1 - success, "out_of_map": 0.0, "truncated": 0.0,
             "path_ratio_median": 1.0}  # fmt: skip
        (tmp_path / "baselines" / name).mkdir(parents=True)
        (tmp_path / "baselines" / name / "eval.json").write_text(json.dumps({"suites": {"static": {name: m}}}))
    text = navigation.render(tmp_path, tmp_path / "baselines")
    assert "| 1_row | `agent.gamma=0.9` | 2 | 2,000 |" in text
    assert "90.0% (85.0%–95.0%)" in text  # final success, mean (min–max) over seeds
    assert "2.0, – min" in text  # time to 90 %: seed 0 at 120 s, seed 1 never
    assert "| static | **static** | 2 | 98.0% (97.0%–99.0%)" in text
    assert "| static | replanning A* | – | 99.9%" in text
    assert "| static | oracle *(privileged)* | – | 100.0%" in text
    # Issue 15's target on the worst seed, beside the oracle and the classical planners bare (like with like:
    # the network alone; the shielded line is not its contender).
    row = (
        "| static | none (network alone) | 2 | ≥ 98.0% | 97.0% | **missed by 1.0 points** | 100.0% | – | – | – | – "
        "| 99.9% | – |"
    )
    assert row in text
    assert "| static | – | 98.5% |" in text  # what the shield contributes: the line bare (not run here) and shielded


def test_a_forecasters_row_reads_its_supervised_budget_and_is_a_planner_alone(tmp_path):
    """A final row of forecasters (``run.sh forecast``) has no RL frames: its budget is its updates, and
    bare it is the tracked planner searching with it, not a network alone."""
    for seed, success in ((0, 0.99), (1, 0.98)):
        run = tmp_path / "final" / "forecast" / f"seed{seed}"
        run.mkdir(parents=True)
        (run / "metrics.json").write_text(json.dumps({"updates": 1500, "wall_s": 90.0 * (seed + 1)}))
        m = {"success": success, "collision": 1 - success, "out_of_map": 0.0, "truncated": 0.0,
             "path_ratio_median": 1.01, "unreachable": 0, "episodes": 10}  # fmt: skip
        (run / "eval.json").write_text(json.dumps({"suites": {"static": {"forecast": m}}}))
    text = navigation.render(tmp_path, tmp_path / "baselines")
    budget = "- forecast: seed 0: 1,500 supervised updates in 1.5 min; seed 1: 1,500 supervised updates in 3.0 min"
    assert budget in text
    assert "| static | none (planner alone) | 2 | ≥ 98.0% | 98.0% | met |" in text


def test_the_forecast_ablation_reads_one_evaluation_per_row_and_its_flags(tmp_path):
    def metrics(success):
        return {"success": success, "collision": 1 - success, "out_of_map": 0.0, "truncated": 0.0}

    group = tmp_path / "forecast_ablation"
    for row, policy, flags, success in (("0_forecast", "forecast+shield", "", 0.99),
                                        ("10_one_speed", "forecast+shield", "", 0.97),
                                        ("4_one_hull", "forecast+shield", " --track-bins=none", 0.98)):  # fmt: skip
        (group / row).mkdir(parents=True)
        command = (f"python -m aenav.evaluate --policy shield:forecast:F --suites moving --episodes 1000 --threads 1 "
                   f"--out {group / row}{flags}")  # fmt: skip
        result = {"command": command, "suites": {"moving_1": {policy: metrics(success)}}}
        (group / row / "eval.json").write_text(json.dumps(result))
    (tmp_path / "baselines" / "oracle").mkdir(parents=True)
    oracle = {"suites": {"moving_1": {"oracle": metrics(1.0)}}, "privileged": ["oracle"]}
    (tmp_path / "baselines" / "oracle" / "eval.json").write_text(json.dumps(oracle))
    text = navigation.render(tmp_path, tmp_path / "baselines")
    assert "| 0_forecast | `shield:forecast:F` | 99.0% (1.0%) |" in text
    assert "| 4_one_hull | `shield:forecast:F` `--track-bins=none` | 98.0% (2.0%) |" in text
    assert "| *reference* | oracle *(privileged)* (`sota_runs/baselines/`) | 100.0% (0.0%) |" in text
    assert text.index("| 0_forecast ") < text.index("| 4_one_hull ") < text.index("| 10_one_speed ")  # by number


def test_the_speeds_sweep_target_asks_for_more_than_the_best_classical_planner_at_every_speed():
    """Issue 15's last target, from the row's runs on the ``speeds`` suites (``sota_runs/dynamic/``): the worst
    seed strictly above the best non-privileged planner with the same help; a tie is a miss."""

    def suite(**rates):
        return {name: {"success": v} for name, v in rates.items()}

    bases = {"suites": {"speed_0.25": suite(**{"predictive_tracked+shield": 0.99, "oracle": 1.0, "straight": 0.5}),
                        "speed_1": suite(**{"predictive_tracked+shield": 0.97, "astar+shield": 0.98})}}  # fmt: skip
    runs = [{"suites": {"speed_0.25": {"x+shield": {"success": s}, "x": {"success": 0.6}},
                        "speed_1": {"x+shield": {"success": 0.98}}}} for s in (0.995, 0.992)]  # fmt: skip
    lines = navigation.sweep_rows(runs, bases, "none (planner alone)")
    assert lines[0].startswith("| speed_0.25 | shield | 2 | > 99.0% (predictive, tracked + shield) | 99.2% | met |")
    assert "| 100.0% |" in lines[0]  # the oracle beside it
    assert lines[1].startswith("| speed_0.25 | none (planner alone) | 2 | > 50.0% (straight line) | 60.0% | met |")
    assert lines[2].startswith("| speed_1 | shield | 2 | > 98.0% (replanning A* + shield) | 98.0% | **missed** (level")
    assert len(lines) == 3  # no bare classical planner on speed_1: nothing to be above
    assert "**not evaluated**" in navigation.sweep_rows([], bases, "none")[0]


def test_a_margin_over_the_best_classical_planner_is_capped_below_the_oracle():
    def baselines(oracle):
        return {"suites": {"moving_0.5": {"predictive+shield": {"success": 0.972}, "apf+shield": {"success": 0.965},
                                          "oracle": {"success": oracle}}}}  # fmt: skip

    target = navigation.Target("moving_0.5", 0.985, 0.95, shielded_margin=0.02)
    assert navigation.asked(target, "+shield", baselines(1.0))[0] == pytest.approx(0.992)
    assert navigation.asked(target, "+shield", baselines(0.99))[0] == pytest.approx(0.985)  # capped at 99.0 − 0.5
    assert navigation.asked(target, "", baselines(1.0)) == (0.95, "≥ 95.0%")  # no bare margin, no bare planner


def test_latency_targets_are_read_per_map_kind():
    machine = {"cpu": "cpu", "cores": 2, "torch_threads": 1, "date": "today"}
    rows = {"aenav.Policy (a)": {"one_robot_p99_ms": 3.0, "per_robot_at_1024_us": 10.0},
            "aenav.Policy (b, moving maps)": {"one_robot_p99_ms": 3.0, "per_robot_at_1024_us": 150.0}}  # fmt: skip
    lines = navigation.latency_lines([{"command": "python -m aenav.bench.inference", "machine": machine, "rows": rows}])
    static, moving = (next(line for line in lines if name in line) for name in rows)
    assert "≤ 2 |" in static and "**missed** (p99 by 1.00 ms)" in static
    assert "≤ 10 |" in moving and "**missed** (B = 1024 by 50 µs)" in moving
    assert navigation.latency_lines([])[0].startswith("(not measured yet")


def test_a_latency_target_is_met_at_either_thread_count():
    def run(threads, p99, per_robot):
        machine = {"cpu": "cpu", "cores": 2, "torch_threads": threads, "date": "today"}
        rows = {"aenav.Policy (a)": {"one_robot_p99_ms": p99, "per_robot_at_1024_us": per_robot}}
        return {"command": f"bench --threads {threads}", "machine": machine, "rows": rows}

    lines = navigation.latency_lines([run(2, 3.0, 15.0), run(1, 1.5, 30.0)])
    row = next(line for line in lines if "aenav.Policy (a)" in line)
    assert "| 3.00 / 1.50 |" in row and "| 15.0 / 30.0 |" in row and row.endswith("| met |")
    assert "2 / 1 threads" in lines[2]
    lines = navigation.latency_lines([run(2, 3.0, 25.0), run(1, 2.5, 30.0)])
    assert "**missed** (p99 by 0.50 ms, B = 1024 by 5 µs)" in next(line for line in lines if "(a)" in line)
    lines = navigation.latency_lines([run(2, 2.03, 15.0)])  # a near miss reads as one, not as "by 0.0 ms"
    assert "**missed** (p99 by 0.03 ms)" in next(line for line in lines if "(a)" in line)


@pytest.mark.parametrize(
    "recorded, now",
    [(["agent.action=vector", "agent.gamma=0.9"], ["env.action=vector", "agent.gamma=0.9"]),
     (["ae.visits=false", "ae.history=2", "ae.pose=absolute", "ae.patch_size=7"],
      ["obs.visits=false", "obs.history=2", "obs.pose=absolute", "obs.patch_size=7"]),
     (["ae=local"], ["obs=local"]), (["ae=none"], ["obs=raw"]), (["agent=td3_local"], ["agent=td3", "obs=local"]),
     (["agent=ddpg_raw", "env=grid10"], ["agent=ddpg", "obs=raw", "env=grid10"]),
     (["agent=td3_local", "ae=local", "ae.visits=true"], ["agent=td3", "obs=local", "obs.visits=true"]),
     (["ae=ego", "ae.patch_size=7"], ["obs=ego", "ae.patch_size=7"]),  # the autoencoder's patch: still ae's
     (["obs.visits=true", "ae.epochs=3"], ["obs.visits=true", "ae.epochs=3"])],
)  # fmt: skip
def test_recorded_overrides_are_shown_as_they_are_spelt_now(recorded, now):
    assert navigation.renamed(recorded) == now


def test_an_old_run_dir_is_reported_in_todays_keys(tmp_path):
    run = tmp_path / "ablation" / "2_no_visits" / "seed0"
    fake_run(run, [0.5, 0.6], [60, 120])
    (run / ".hydra" / "overrides.yaml").write_text("- experiment=local_td3\n- ae.visits=false\n- seed=0\n")
    assert "| 2_no_visits | `obs.visits=false` | 1 | 2,000 |" in navigation.render(tmp_path, tmp_path / "baselines")


def test_committed_navigation_report_is_what_the_runs_give():
    if not (navigation.ROOT / "README.md").is_file():
        pytest.skip("no committed navigation runs")
    assert (navigation.ROOT / "README.md").read_text() == navigation.render()


def _metrics(path, successes, converged_at=None):
    path.mkdir(parents=True)
    (path / ".hydra").mkdir()
    (path / ".hydra" / "config.yaml").write_text("train:\n  eval_every: 1000\n")
    evaluations = [{"frames": 1000 * (k + 1), "episodes": 10 * (k + 1), "seconds": 60.0 * (k + 1), "success": v,
                    "episode_length": 30.0} for k, v in enumerate(successes)]  # fmt: skip
    convergence = {"converged": False, "rule": "r"}
    if converged_at is not None:
        convergence = {"converged": True, "rule": "r", **evaluations[converged_at]}
    metrics = {"final_eval": evaluations[-1], "evaluations": evaluations, "frames": 1000 * len(successes),
               "seconds": 60.0 * len(successes), "convergence": convergence}  # fmt: skip
    (path / "metrics.json").write_text(json.dumps(metrics))


def _speeds_eval(path, name, success):
    path.mkdir(parents=True, exist_ok=True)
    suites = {f"speed_{v:g}": {name: {"success": success[name] - v / 10, "collision": 0.1, "out_of_map": 0.0,
                                      "truncated": 0.0}} for v in (0.0, 0.25, 0.5, 0.75, 1.0)}  # fmt: skip
    (path / "eval.json").write_text(json.dumps({"suites": suites}))


def test_paper_report_fills_every_section_from_run_files(tmp_path):
    from aenav.reports import figures, paper

    for k in range(2):
        _metrics(tmp_path / "table1/runs/ddpg_raw_grid10" / f"seed{k}", [0.1, 0.2])
        _metrics(tmp_path / "table1/runs/ddpg_paper_grid40" / f"seed{k}", [0.0, 0.05])
        _metrics(tmp_path / "navigation/final/static" / f"seed{k}", [0.9, 0.95, 0.97], converged_at=0)
        _speeds_eval(tmp_path / "dynamic/paper" / f"seed{k}", f"seed{k}", {f"seed{k}": 0.3})
        _speeds_eval(tmp_path / "dynamic/local_td3" / f"seed{k}", f"seed{k}", {f"seed{k}": 0.95})
    for name, success in (("straight", 0.6), ("astar", 0.99), ("apf", 0.5), ("astar+shield", 0.97), ("oracle", 1.0)):
        _speeds_eval(tmp_path / "dynamic/baselines" / name, name, {name: success})
    text = paper.render(tmp_path)
    assert "| raw grid, `obs=raw` | 10×10 | 2 | 2,000 (1,000) |" in text
    assert "no: 0 of 2 within 2,000 frames" in text and "0.14 / 462,815 / 2,437" in text
    # converged at the first evaluation: 60 s, 1000 frames, 10 episodes
    assert "| 2 of 2 | 0.02 (0.02–0.02) | 1,000 (1,000–1,000) | 10 (10–10) |" in text
    assert "| 0.5 | **paper (`obs=paper`)** | 2 | 25.0% (25.0%–25.0%) |" in text
    assert "| 1 | replanning A* | – | 89.0% |" in text
    assert "| 1 | replanning A* + shield | – | 87.0% |" in text and "| 1 | oracle *(privileged)* | – | 90.0% |" in text
    # Learned + shield is never set against the bare planners: local_td3 has no shielded run here, and the
    # network alone (95 % - v/10) meets the best bare classical planner, A* (99 % - v/10).
    assert "local_td3`), the network alone: does learning beat" in text and "+ shield" not in text.split("## 8.")[1]
    assert "| The AE features let the policy avoid obstacles | does not hold |" in text  # 30 % < straight 60 %
    assert "| The AE state makes 40×40 converge | does not hold (at this budget) |" in text
    assert "not reproduced at this budget" in text
    written = figures.make_figures(tmp_path)
    assert {p.name for p in written} >= {"curves_ddpg_raw_grid10.png", "fig7_paths.png", "dynamic_success.png"}
    assert "![dynamic_success](figures/dynamic_success.png)" in paper.render(tmp_path)
    assert "![curves_ddpg_paper_grid40](table1/curves_ddpg_paper_grid40.png)" in paper.render(tmp_path)


def test_paper_budget_runs_settle_the_convergence_claims(tmp_path):
    """Runs at the paper's own budget (table1/paper_budget/) take over the verdicts: no "at this budget"."""
    from aenav.reports import figures, paper

    for k in range(2):
        _metrics(tmp_path / "table1/runs/ddpg_raw_grid10" / f"seed{k}", [0.1, 0.2])
        short = tmp_path / "table1/runs/ddpg_raw_grid20" / f"seed{k}"
        _metrics(short, [0.1, 0.2])
        (short / "metrics.json").write_text(json.dumps({**json.loads((short / "metrics.json").read_text()),
                                                        "updates_per_s": 50.0}))  # fmt: skip
        for group, converged_at in (("ddpg_raw_grid10", 1), ("ddpg_paper_grid40", None), ("ddpg_raw_grid40", None)):
            run = tmp_path / "table1/paper_budget" / group / f"seed{k}"
            _metrics(run, [0.5, 0.95, 0.96, 0.97], converged_at=converged_at)
            metrics = json.loads((run / "metrics.json").read_text())
            metrics.update(frames=480_000, updates_per_s=100.0)
            (run / "metrics.json").write_text(json.dumps(metrics))
    text = paper.render(tmp_path)
    verdicts = text.split("## 8.")[1]
    assert "| Raw-grid DDPG converges at 10×10 | holds | Table 1: 2 of 2 seeds converged within 480,000" in verdicts
    assert (
        "| Raw-grid DDPG does not converge at 40×40 | holds | Table 1: 0 of 2 seeds converged within 480,000"
        in verdicts
    )
    assert "| The AE state makes 40×40 converge | does not hold | Table 1: 0 of 2 seeds converged within 480,000" in (
        verdicts
    )
    # 20×20 has only the short runs: not settled, with the time a paper-budget run would take
    assert "| Raw-grid DDPG converges at 20×20 | not reproduced at this budget |" in verdicts
    assert "at the paper's 5,849,234 steps a run would take about 32 h" in verdicts  # at 50 updates/s
    assert "| raw grid, `obs=raw`, the paper's budget | 10×10 | 2 | 480,000 (1,000) |" in text
    written = {p.name for p in figures.make_figures(tmp_path)}
    assert {"curves_ddpg_raw_grid10.png", "curves_paper_budget_ddpg_raw_grid10.png"} <= written
    shown = "![curves_paper_budget_ddpg_paper_grid40](table1/curves_paper_budget_ddpg_paper_grid40.png)"
    assert shown in paper.render(tmp_path)  # once the figure is drawn


def test_committed_sota_readme_is_what_the_runs_give():
    from aenav.reports import paper

    assert (paper.ROOT / "README.md").read_text() == paper.render()
