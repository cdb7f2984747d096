"""One outcome vocabulary: the training evaluator and the evaluation rollout count the same
episodes the same way; and the TorchRL adapter that the training checkpoints rely on."""

from __future__ import annotations

import pytest
import torch
from tensordict.nn import TensorDictModule
from torchrl.collectors import Collector

from aenav.encoders.config import ObsConfig
from aenav.envs.factory import make_env
from aenav.evaluation.rollout import rollout
from aenav.planners import StraightLine
from aenav.task import NavConfig, NavTask
from aenav.task.outcomes import OUTCOMES, outcome_index, outcome_rates
from aenav.training import torchrl_compat
from aenav.training.evaluator import Evaluator


def straight_actor() -> TensorDictModule:
    """The straight-line heading, as a TorchRL actor on the env's own keys."""

    def heading(position: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        delta = target - position
        return torch.atan2(delta[..., 1:], delta[..., :1])

    return TensorDictModule(heading, in_keys=["position", "target"], out_keys=["action"])


@pytest.mark.parametrize("moving", [False, True])
def test_training_and_evaluation_count_the_same_episodes_alike(moving):
    nav = NavConfig(grid_size=20, moving=moving, max_steps=60)
    env = make_env(nav, ObsConfig(kind="raw"), None, batch_size=64, seed=5, for_agent=True)
    training = Evaluator(env, seed=5, max_steps=nav.max_steps)(straight_actor())
    evaluation = rollout(NavTask(nav, seed=5), StraightLine(), 64).rates()
    assert set(OUTCOMES) <= training.keys() and sum(evaluation.values()) == pytest.approx(1.0)
    assert {k: training[k] for k in OUTCOMES} == pytest.approx(evaluation)
    assert len({v for v in evaluation.values() if v > 0}) >= 2  # more than one outcome happens


def test_outcome_index_orders_events_and_marks_running_episodes():
    t, f = torch.tensor([True]), torch.tensor([False])
    assert int(outcome_index(f, t, f, f)) == OUTCOMES.index("collision")
    assert int(outcome_index(f, f, f, t)) == OUTCOMES.index("truncated")
    assert int(outcome_index(f, f, f, f)) == -1
    with pytest.raises(ValueError, match="still runs"):
        outcome_rates(torch.tensor([0, -1]))


def test_collector_carrier_round_trip():
    env = make_env(NavConfig(grid_size=10), ObsConfig(kind="raw"), None, batch_size=4, seed=0, for_agent=True)
    collector = Collector(env, straight_actor(), frames_per_batch=8, total_frames=16)
    next(iter(collector))
    saved = torchrl_compat.collector_carrier(collector)
    assert "position" in saved.keys()  # noqa: SIM118 - TensorDict has no __contains__
    fresh = Collector(env, straight_actor(), frames_per_batch=8, total_frames=16)
    torchrl_compat.load_collector_carrier(fresh, saved)
    assert torch.equal(torchrl_compat.collector_carrier(fresh)["position"], saved["position"])
    collector.shutdown()
    fresh.shutdown()


def test_adapter_refuses_another_torchrl_minor_version():
    torchrl_compat.check_version()  # the installed one
    with pytest.raises(RuntimeError, match=r"written for torchrl 0\.14"):
        torchrl_compat.check_version("0.15.0")
