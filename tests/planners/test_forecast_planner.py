"""The tracked planner ranking by a learned forecast: the same planner at weight 0, loadable by spec."""

from __future__ import annotations

import pytest
import torch

from aenav.evaluation.policies import load_policy
from aenav.evaluation.rollout import rollout
from aenav.forecast import ForecastConfig, ForecastNet, save_forecaster
from aenav.planners import TrackedPlanner
from aenav.planners.forecast import BOXED_SCALE, STATIC_HORIZON, ForecastPlanner
from aenav.shield import SafetyShield
from aenav.task import NavConfig, NavTask

SMALL = ForecastConfig(channels=4, dilations=[1, 2])


def _episodes(policy, seed=11, batch=12):
    return rollout(NavTask(NavConfig(moving=True, v_max=1.0), seed=seed), policy, batch, record_obstacles=False)


def test_weight_zero_is_the_tracked_planner_with_the_same_second_search():
    torch.manual_seed(0)
    for scale in (BOXED_SCALE, 1.0):  # the default (predictive_boxed's), and none
        plain = _episodes(TrackedPlanner(boxed_scale=scale))
        ranked = _episodes(ForecastPlanner(ForecastNet(SMALL), weight=0.0, boxed_scale=scale))
        assert torch.equal(plain.path, ranked.path) and torch.equal(plain.outcome, ranked.outcome)


def test_the_forecast_changes_the_ranking():
    torch.manual_seed(0)
    net = ForecastNet(SMALL)
    with torch.no_grad():
        net.net[-1].bias.fill_(5.0)  # every cell is forecast occupied: ranking by it moves no branch
        net.net[-1].weight.zero_()
    even = _episodes(ForecastPlanner(net, weight=4.0))
    assert torch.equal(even.path, _episodes(TrackedPlanner(boxed_scale=BOXED_SCALE)).path)
    with torch.no_grad():
        net.net[-1].weight.normal_()  # a forecast that differs between cells does
    assert not torch.equal(_episodes(ForecastPlanner(net, weight=4.0)).path, even.path)


def _constant(logit: float) -> ForecastNet:
    net = ForecastNet(SMALL)
    with torch.no_grad():
        net.net[-1].weight.zero_()
        net.net[-1].bias.fill_(logit)
    return net


def test_fallback_to_a_forecast_of_the_bound_itself_changes_nothing():
    """Every cell forecast occupied: the likely occupancy is the bound, and the second search finds no deeper branch."""
    torch.manual_seed(0)
    plain = _episodes(ForecastPlanner(_constant(5.0), weight=0.0))
    assert torch.equal(_episodes(ForecastPlanner(_constant(5.0), weight=0.0, fallback=0.5)).path, plain.path)


def test_fallback_to_an_empty_forecast_acts_where_the_robot_is_boxed_in():
    """Nothing forecast: where the bound boxes a robot in, the second search goes where the bound would not."""
    torch.manual_seed(0)
    plain = _episodes(ForecastPlanner(_constant(-5.0), weight=0.0), batch=24)
    trusting = _episodes(ForecastPlanner(_constant(-5.0), weight=0.0, fallback=0.5), batch=24)
    assert not torch.equal(trusting.path, plain.path)


def _first_steps_in_the_bound(sound_steps: int) -> tuple[int, int]:
    """Over episodes with nothing forecast, (boxed-in robots, those whose next step enters the bound)."""
    counts = [0, 0]

    class Checking(ForecastPlanner):
        def _boxed_in(self, task, position, target, blocked, cost, penalty, heading, survived, moving):
            super()._boxed_in(task, position, target, blocked, cost, penalty, heading, survived, moving)
            rows = (moving & (survived > 0) & (survived < len(blocked))).nonzero().squeeze(1)
            _, out, hit = task.move_robot(position[rows], heading[rows], blocked[0], grid_index=rows)
            counts[0] += rows.numel()
            counts[1] += int((out | hit).sum())

    torch.manual_seed(0)
    _episodes(Checking(_constant(-5.0), weight=0.0, fallback=0.5, sound_steps=sound_steps), batch=24)
    return counts[0], counts[1]


def test_sound_steps_keep_the_fallbacks_next_step_out_of_the_bound():
    """Trusting an empty forecast from the first step, some boxed-in robots step into the bound; keeping
    the first step sound, none does (a sound first step always exists where the robot is boxed in)."""
    boxed, entering = _first_steps_in_the_bound(0)
    assert boxed > 0 and entering > 0
    boxed, entering = _first_steps_in_the_bound(1)
    assert boxed > 0 and entering == 0


def test_loads_by_spec_bare_and_shielded(tmp_path):
    save_forecaster(ForecastNet(SMALL), tmp_path / "forecast.pt")
    name, planner = load_policy(f"forecast:{tmp_path}")
    assert name == "forecast" and isinstance(planner, ForecastPlanner) and planner.history.depth == 8
    name, shielded = load_policy(f"shield:forecast:{tmp_path / 'forecast.pt'}")
    assert name == "forecast+shield" and isinstance(shielded, SafetyShield)
    assert _episodes(shielded, batch=4).rates()["success"] >= 0.0


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="weight"):
        ForecastPlanner(ForecastNet(SMALL), weight=-1.0)
    for fallback in (0.0, 1.0, "high"):
        with pytest.raises(ValueError, match="fallback"):
            ForecastPlanner(ForecastNet(SMALL), fallback=fallback)
    for steps in (-1, 3, 1.0):
        with pytest.raises(ValueError, match="sound_steps"):
            ForecastPlanner(ForecastNet(SMALL), fallback=0.5, sound_steps=steps)
    with pytest.raises(ValueError, match="depth"):
        ForecastPlanner(ForecastNet(ForecastConfig(depth=10, channels=4, dilations=[1])), depth=8)
    for weight in (-1.0, "high"):
        with pytest.raises(ValueError, match="boxed_weight"):
            ForecastPlanner(ForecastNet(SMALL), boxed_weight=weight)


def test_boxed_weight_is_the_forecasts_weight_in_the_second_search_alone():
    """Left out, the forecast weighs the second search as every other; at 0 the second search is the tracked
    planner's; without a second search (``boxed_scale=1``) it changes nothing."""
    torch.manual_seed(0)
    net = ForecastNet(SMALL)
    with torch.no_grad():
        net.net[-1].weight.normal_()
    same = _episodes(ForecastPlanner(net, boxed_scale=16.0), batch=24).path
    assert torch.equal(_episodes(ForecastPlanner(net, boxed_scale=16.0, boxed_weight=1.0), batch=24).path, same)
    assert not torch.equal(_episodes(ForecastPlanner(net, boxed_scale=16.0, boxed_weight=0.0), batch=24).path, same)
    plain = _episodes(ForecastPlanner(net, boxed_scale=1.0), batch=24).path
    assert torch.equal(_episodes(ForecastPlanner(net, boxed_scale=1.0, boxed_weight=0.0), batch=24).path, plain)
    with pytest.raises(ValueError, match="looks 2 steps ahead"):
        ForecastPlanner(ForecastNet(ForecastConfig(horizon=2, channels=4, dilations=[1])))


def test_the_search_reads_the_forecast_of_the_robots_whose_obstacles_move_only():
    """A robot whose grid stays is not forecast (its obstacles do not move); ``ahead`` is asked for the
    others alone, by their rows in the batch, and the planner goes on with a full batch of headings."""
    asked = []

    class Recording(ForecastPlanner):
        def ahead(self, history, rows, position):
            asked.append(rows.clone())
            return super().ahead(history, rows, position)

    planner = Recording(ForecastNet(SMALL), weight=4.0)
    task = NavTask(NavConfig(moving=True, v_max=1.0), seed=3)
    state = task.reset(3)
    still = state.grid[1].clone()
    for _ in range(planner.history.settle + 2):  # robot 1's grid stays the same: it settles as static
        grid = state.grid.clone()
        grid[1] = still
        heading = planner.act(grid, state.position, state.target)
        assert heading.shape == (3,)
        state, _ = task.step(state, heading)
    assert asked[-1].tolist() == [0, 2]


def test_the_search_reads_the_whole_maps_forecast_within_its_reach():
    """``ahead`` runs the forecaster on the window around each robot that the search and the bound
    can touch: there it is the whole map's forecast (to float rounding), and 0 beyond."""
    from aenav.shield.history import reach_in_cells

    torch.manual_seed(1)
    planner = ForecastPlanner(ForecastNet(SMALL), weight=4.0)
    task = NavTask(NavConfig(moving=True, v_max=1.0), seed=4)
    state = task.reset(6)
    for _ in range(5):
        heading = planner.act(state.grid, state.position, state.target)
        rows = torch.arange(6)
        ahead = planner.ahead(planner.history, rows, state.position)
        whole = planner.probabilities(planner.history)
        reach = reach_in_cells(planner.horizon, planner.step_size, 0.1)
        centre = (state.position / 0.1).floor().long().clamp(0, 39).flip(-1)
        cells = torch.arange(40)
        near = (cells - centre[:, :1]).abs()[:, :, None].maximum((cells - centre[:, 1:]).abs()[:, None, :]) <= reach
        torch.testing.assert_close(ahead, whole * near[:, None], rtol=0, atol=1e-6)
        state, _ = task.step(state, heading)


def test_boxed_scale_searches_again_only_where_the_bound_boxes_a_robot_in():
    """The scaled second search may change the heading of a robot whose every branch dies within the
    horizon, and of no other; over these episodes it changes some. Without a risk term, nothing to scale."""
    changed = [0]

    class Checking(TrackedPlanner):
        def _rerank_boxed(self, task, history, position, target, blocked, cost, heading, survived, moving):
            before = heading.clone()
            super()._rerank_boxed(task, history, position, target, blocked, cost, heading, survived, moving)
            boxed = moving & (survived > 0) & (survived < len(blocked))
            assert torch.equal(heading[~boxed], before[~boxed])
            changed[0] += int((heading != before).sum())

    torch.manual_seed(0)
    _episodes(Checking(boxed_scale=100.0), batch=24)
    assert changed[0] > 0
    torch.manual_seed(0)
    riskless = _episodes(TrackedPlanner(risk=0.0)).path
    assert torch.equal(_episodes(TrackedPlanner(risk=0.0, boxed_scale=100.0)).path, riskless)


def test_boxed_scale_one_is_the_planner_itself_and_loads_by_spec():
    torch.manual_seed(0)
    assert torch.equal(_episodes(TrackedPlanner(boxed_scale=1.0)).path, _episodes(TrackedPlanner()).path)
    name, planner = load_policy("predictive_tracked[boxed_scale=4]")
    assert name == "predictive_tracked[boxed_scale=4]" and planner.boxed_scale == 4.0
    boxed = load_policy("predictive_boxed")[1]  # the classical baseline: the same planner, by name
    torch.manual_seed(0)
    assert isinstance(boxed, TrackedPlanner) and boxed.boxed_scale == 4.0
    assert torch.equal(_episodes(boxed).path, _episodes(planner).path)
    for scale in (0, -1.0, "high", float("inf")):
        with pytest.raises(ValueError, match="boxed_scale"):
            TrackedPlanner(boxed_scale=scale)


def test_the_forecast_planner_searches_settled_grids_one_step_deep_unless_told(tmp_path):
    """Its own default (``STATIC_HORIZON``); the tracked planners keep their whole search there; by spec, three."""
    save_forecaster(ForecastNet(SMALL), tmp_path / "forecast.pt")
    assert ForecastPlanner(ForecastNet(SMALL)).static_horizon == STATIC_HORIZON == 1
    assert TrackedPlanner().static_horizon == TrackedPlanner().horizon == 3
    assert load_policy(f"forecast:{tmp_path}")[1].static_horizon == 1
    assert load_policy(f"forecast[static_horizon=3]:{tmp_path}")[1].static_horizon == 3


def test_the_forecast_planner_searches_the_boxed_in_again_unless_told(tmp_path):
    """Its own default (``BOXED_SCALE``, ``predictive_boxed``'s); the tracked planner has no second search."""
    save_forecaster(ForecastNet(SMALL), tmp_path / "forecast.pt")
    assert ForecastPlanner(ForecastNet(SMALL)).boxed_scale == BOXED_SCALE == 4.0
    assert TrackedPlanner().boxed_scale == 1.0
    assert load_policy(f"forecast:{tmp_path}")[1].boxed_scale == 4.0
    assert load_policy(f"forecast[boxed_scale=1]:{tmp_path}")[1].boxed_scale == 1.0
