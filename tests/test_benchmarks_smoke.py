"""The benchmark scripts run and write their tables (speed is measured by them, never asserted here)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import torch

from aenav.bench import ae_throughput, checkpoint_size, common, env_throughput


@pytest.mark.parametrize("module, name", [(env_throughput, "env_throughput"), (ae_throughput, "ae_throughput"),
                                          (checkpoint_size, "checkpoint_size")])  # fmt: skip
def test_benchmark_writes_table_and_json(tmp_path, module, name):
    module.main(["--quick", "--out", str(tmp_path)])
    payload = json.loads((tmp_path / f"{name}.json").read_text())
    assert payload["command"].startswith(f"python -m aenav.bench.{name} --quick")
    assert (tmp_path / f"{name}.md").read_text().startswith("# ")


def test_machine_names_the_cpu_generation_and_the_kernels_vector_instructions(monkeypatch, tmp_path):
    cpuinfo = tmp_path / "cpuinfo"
    cpuinfo.write_text("processor\t: 0\ncpu family\t: 26\nmodel\t\t: 2\nmodel name\t: AMD EPYC\n\n"
                       "processor\t: 1\ncpu family\t: 25\nmodel name\t: other\n")  # fmt: skip
    real = common.Path
    monkeypatch.setattr(common, "Path", lambda p: cpuinfo if p == "/proc/cpuinfo" else real(p))
    capability = torch.backends.cpu.get_cpu_capability()
    assert common.machine()["cpu"] == f"AMD EPYC (family 26, model 2; {capability})"
    monkeypatch.setattr(common, "Path", lambda p: tmp_path / "missing")
    assert common.machine()["cpu"].endswith(f"({capability})")


def test_a_timings_command_names_the_allocator_settings_it_ran_with(monkeypatch):
    """A batch decision's time depends on how the C allocator returns memory: a command that was
    timed under such settings reproduces only with them, so it names them first."""
    for name in common.ALLOCATOR_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    argv = ["--threads", str(torch.get_num_threads())]  # bench_args sets torch's threads: left as they are
    assert common.bench_args("aenav.bench.x", None, argv)[1] == f"python -m aenav.bench.x {' '.join(argv)}"
    monkeypatch.setenv("MALLOC_TRIM_THRESHOLD_", "2147483648")
    monkeypatch.setenv("MALLOC_MMAP_THRESHOLD_", "1073741824")
    _, command = common.bench_args("aenav.bench.x", None, argv)
    assert command.startswith("MALLOC_MMAP_THRESHOLD_=1073741824 MALLOC_TRIM_THRESHOLD_=2147483648 python -m ")


@pytest.mark.parametrize("flag", ["--policy", "--moving"])
def test_inference_refuses_a_policy_without_a_label(tmp_path, flag):
    from aenav.bench import inference

    with pytest.raises(SystemExit, match=f"{flag} must be LABEL=PATH"):
        inference.main(["--quick", "--out", str(tmp_path), flag, "agent.pt"])


def test_inference_times_only_the_given_planners(tmp_path):
    """``--no-baselines``: the rows are the given policies; with none given, a clear error."""
    from aenav.bench import inference

    with pytest.raises(SystemExit, match="--no-baselines leaves nothing to time"):
        inference.main(["--quick", "--no-baselines", "--out", str(tmp_path)])
    path = Path(__file__).parents[1] / "sota_runs/navigation/final/route/seed0/agent.pt"
    inference.main(["--quick", "--no-baselines", "--out", str(tmp_path), "--policy", f"route=shield:{path}"])
    rows = json.loads((tmp_path / "inference.json").read_text())["rows"]
    assert list(rows) == ["aenav.Policy (route)"]
    # a planner spec (here a classical one, shielded) is timed under its own label, not as an aenav.Policy
    tracked = "tracked=shield:predictive_tracked"
    inference.main(["--quick", "--no-baselines", "--out", str(tmp_path), "--moving", tracked, "--track-bins", "none"])
    written = json.loads((tmp_path / "inference.json").read_text())
    assert list(written["rows"]) == ["tracked, moving maps"] and "--track-bins none" in written["command"]


def test_inference_measures_the_policies_in_turns_and_takes_each_ones_median(tmp_path, monkeypatch):
    """Repeated measurements go round the policies (a slow spell of the machine lands in one measurement of
    several, not in all of one's), and each row is the median of its own."""
    from aenav.bench import inference

    order, values = [], iter([1.0, 9.0, 2.0, 8.0, 30.0, 7.0])  # a, b, a, b, a, b

    def fake_latency(policy, config, *, calls):
        order.append(policy.name)
        v = next(values)
        return {"one_robot_p50_ms": v, "one_robot_p99_ms": v, "per_robot_at_1024_us": v, "decisions_per_s_at_1024": v}

    monkeypatch.setattr(inference, "latency", fake_latency)
    inference.main(["--repeats", "3", "--no-baselines", "--out", str(tmp_path), "--policy", "a=straight",
                    "--moving", "b=predictive"])  # fmt: skip
    assert order == ["straight", "predictive"] * 3
    rows = json.loads((tmp_path / "inference.json").read_text())["rows"]
    assert rows["a"]["one_robot_p99_ms"] == 2.0 and rows["b, moving maps"]["one_robot_p99_ms"] == 8.0


def test_side_by_side_writes_every_part(tmp_path):
    """The three parts run and land in one table; SB3's part only where the [bench] extra is installed."""
    from aenav.bench import side_by_side

    pytest.importorskip("stable_baselines3")
    side_by_side.main(["--quick", "--threads", "1", "--frames", "640", "--eval-every", "320", "--out", str(tmp_path),
                       "env=grid40", "agent=ddpg_ae"])  # fmt: skip
    payload = json.loads((tmp_path / "side_by_side.json").read_text())
    assert {r["maps"] for r in payload["env"]} == {"static", "moving"}
    assert set(payload["updates"]) == {"pipeline", "bare torch"}
    learners = {r["learner"]: r for r in payload["learners"]}
    assert set(learners) == {"aenav (TorchRL)", "Stable-Baselines3 DDPG"}
    for row in learners.values():  # both judged by the same evaluator at the same frames
        assert [e["frames"] for e in row["evaluations"]][-1] >= 640
        assert 0.0 <= row["best_success"] <= 1.0
    assert "## Time to 5% success" in (tmp_path / "side_by_side.md").read_text()


@pytest.mark.parametrize("flags, match", [(["--frames", "0"], "--frames"), (["--success", "1.5"], "--success"),
                                          (["--eval-every", "-1"], "--eval-every")])  # fmt: skip
def test_side_by_side_names_a_bad_flag_before_running(tmp_path, flags, match):
    from aenav.bench import side_by_side

    with pytest.raises(SystemExit, match=match):
        side_by_side.main(["--quick", "--out", str(tmp_path), *flags])
    assert not (tmp_path / "side_by_side.json").exists()


def test_planner_parts_counts_each_part_under_its_caller(tmp_path):
    """The shield's bounds and the planner's are told apart, and the tracker of either bound under them;
    the env's step between decisions is not counted."""
    from aenav.bench import planner_parts
    from aenav.planners import predictive

    before = predictive.search_headings
    argv = ["--quick", "--batch", "4", "--out", str(tmp_path), "--moving", "tracked=shield:predictive_tracked",
            "--moving", "hull=shield:predictive_tracked[track_bins=none]"]  # fmt: skip
    planner_parts.main(argv)
    runs = json.loads((tmp_path / "planner_parts.json").read_text())["runs"]
    assert "bounds > track" in runs["hull"]["one_robot"]["parts"]  # one hull per source: aenav.shield.tracked
    run = runs["tracked"]
    for key in ("one_robot", "batch_4"):
        parts = run[key]["parts"]
        assert {"bounds", "bounds > binned track", "search > step rule", "shield", "shield > bounds"} <= set(parts)
        assert "step rule" not in parts  # the env's own step, outside the decision
        assert parts["search"]["calls_per_decision"] == 1.0
        top = sum(v["ms_per_decision"] for k, v in parts.items() if " > " not in k)
        assert top <= run[key]["ms_per_decision"]
    ops = run["one_robot"]["ops_per_decision"]  # counted per chain too, the whole decision under ""
    assert ops[""] >= ops["shield"] + ops["search"] and ops["shield"] >= ops["shield > bounds"] > 0
    assert "| shield › bounds |" in (tmp_path / "planner_parts.md").read_text()
    assert predictive.search_headings is before  # the timers are gone afterwards


BAD_PARTS_FLAGS = [(["--moving", "tracked"], "--moving must be LABEL=SPEC"), ([], "nothing to profile"),
                   (["--batch", "0", "--moving", "a=straight"], "--batch must be")]  # fmt: skip


@pytest.mark.parametrize("argv, message", BAD_PARTS_FLAGS)
def test_planner_parts_refuses_bad_flags(tmp_path, argv, message):
    from aenav.bench import planner_parts

    with pytest.raises(SystemExit, match=message):
        planner_parts.main(["--quick", "--out", str(tmp_path), *argv])
    assert not (tmp_path / "planner_parts.json").exists()
