"""Property tests over random headings (any real number) and random maps."""

from __future__ import annotations

import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from aenav.task import NavConfig, NavTask

headings = st.lists(st.floats(-1e4, 1e4, allow_nan=False, allow_infinity=False), min_size=8, max_size=8)


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    moving=st.booleans(),
    grid_size=st.sampled_from([10, 20, 40]),
    actions=st.lists(headings, min_size=1, max_size=25),
)
def test_step_invariants(seed, moving, grid_size, actions):
    cfg = NavConfig(grid_size=grid_size, moving=moving, max_steps=20)
    task = NavTask(cfg, seed=seed)
    state = task.reset(8)
    alive = torch.ones(8, dtype=torch.bool)
    for heading in actions:
        previous = state.position
        state, result = task.step(state, torch.tensor(heading))
        events = torch.stack((result.success, result.collision, result.out_of_map, result.truncated), -1)
        # At most one of the four events per step; terminated is exactly the terminal three.
        assert (events.sum(-1) <= 1).all()
        assert torch.equal(result.terminated, events[:, :3].any(-1))
        # Every step moves exactly d0.
        assert torch.allclose((state.position - previous).norm(dim=-1), torch.full((8,), cfg.step_size), atol=1e-5)
        # Inside the map unless the step reported leaving it.
        inside = ((state.position >= 0) & (state.position <= cfg.map_size)).all(-1)
        assert torch.equal(~inside, result.out_of_map)
        # Reward follows the event.
        distance = (state.position - state.target).norm(dim=-1)
        expected = torch.where(
            result.out_of_map | result.collision, -100.0, torch.where(result.success, 100.0, -distance)
        )
        assert torch.allclose(result.reward, expected)
        alive &= ~(result.terminated | result.truncated)
        if not alive.any():
            break
