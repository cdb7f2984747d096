"""``train.compile=true`` (the default): the compiled update is the eager one up to float reordering,
for both agents and both kinds of TD3 step, also once an agent's calls stop checking every guard,
and one compiled form serves every agent of a kind."""

from __future__ import annotations

import pytest
import torch

from aenav.agents import AgentConfig, build_agent
from aenav.agents.base import GUARDED_CALLS, compiled_step_losses
from aenav.encoders.config import ObsConfig
from aenav.envs.factory import make_env
from aenav.task import NavConfig
from aenav.training.buffer import BUFFER_KEYS, make_buffer

TINY = {"actor_hidden": [16], "critic_hidden": [16], "buffer_size": 512, "batch_size": 32}


def _agents_and_batches(cfg: AgentConfig, updates: int):
    env = make_env(NavConfig(grid_size=10), ObsConfig(kind="raw"), None, batch_size=8, seed=0, for_agent=True,
                   action="vector" if cfg.name == "td3" else "heading")  # fmt: skip
    agents = []
    for _ in range(2):
        torch.manual_seed(0)
        agents.append(build_agent(cfg, env))
    buffer = make_buffer(cfg.buffer_size, cfg.batch_size)
    buffer.extend(env.rollout(16, break_when_any_done=False).reshape(-1).select(*BUFFER_KEYS))
    torch.manual_seed(1)
    return agents, [buffer.sample() for _ in range(updates)]


# past the guarded calls of each kind (TD3: steps with and without the actor)
@pytest.mark.parametrize("name, updates", [("ddpg", GUARDED_CALLS + 2), ("td3", 2 * GUARDED_CALLS + 4)])
def test_compiled_updates_match_eager_ones(name, updates):
    cfg = AgentConfig(name=name, **TINY)
    (eager, compiled), batches = _agents_and_batches(cfg, updates)
    compiled.compile()
    for batch in batches:
        torch.manual_seed(2)  # TD3's target-policy noise: the same draws in both
        expected = eager.update(batch.clone())
        torch.manual_seed(2)
        got = compiled.update(batch.clone())
        assert expected.keys() == got.keys()
        for key in list(expected.keys()):  # a TensorDict iterates over its batch, not its keys
            torch.testing.assert_close(got[key], expected[key], rtol=1e-4, atol=1e-5)
    params = [dict(agent.loss.named_parameters()) for agent in (eager, compiled)]
    assert params[0].keys() == params[1].keys()
    for key in params[0]:
        torch.testing.assert_close(params[1][key], params[0][key], rtol=1e-4, atol=1e-5)
    assert compiled.compiled and not eager.compiled


def test_one_compiled_form_serves_every_agent():
    assert compiled_step_losses() is compiled_step_losses()


def test_an_agent_built_after_another_gets_its_own_settings():
    """A second agent of the same kind and shapes but another discount, built after the first one's
    calls have stopped checking every guard, must not run the first one's graph (its discount baked in)."""
    runs = []
    for gamma in (0.99, 0.5):
        cfg = AgentConfig(name="ddpg", gamma=gamma, **TINY)
        (eager, compiled), batches = _agents_and_batches(cfg, GUARDED_CALLS + 2)
        compiled.compile()
        for batch in batches:
            expected, got = eager.update(batch.clone()), compiled.update(batch.clone())
            torch.testing.assert_close(got["loss_value"], expected["loss_value"], rtol=1e-4, atol=1e-5)
        runs.append(got["loss_value"])
    assert not torch.allclose(runs[0], runs[1])
