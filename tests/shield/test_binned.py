"""track_binned(): the tracked bound's hypotheses kept per velocity bin and carried box by box, as
sound as the hull per source, and narrower."""

from __future__ import annotations

import pytest
import torch

from aenav.evaluation.rollout import rollout
from aenav.planners import TrackedPlanner
from aenav.shield.binned import BinnedTracks, track_binned
from aenav.shield.history import GridHistory
from aenav.shield.tracked import track
from aenav.task import NavConfig, NavTask
from aenav.task.obstacles import move_obstacles, rasterise
from tests.helpers import moving_grids


def _near(position: torch.Tensor, reach: int, n: int = 40) -> torch.Tensor:
    centre = (position / 0.1).floor().long().clamp(0, n - 1).flip(-1)
    cells = torch.arange(n)
    return (cells - centre[:, :1]).abs()[:, :, None].maximum((cells - centre[:, 1:]).abs()[:, None, :]) <= reach


@pytest.mark.parametrize("v_max", [0.5, 1.0])
def test_boxes_carried_from_grid_to_grid_stay_sound_and_narrower_than_one_hull(v_max):
    """The task's own dynamics (reflections, obstacles passing through each other) and robots' restarts
    (1 and 4 start other episodes halfway): every obstacle near a robot stays inside every bound, and
    the bounds hold fewer cells than those of one hull per source on the same grids."""
    first, other = moving_grids(v_max, batch=12, steps=34, seed=3), moving_grids(v_max, batch=12, steps=34, seed=9)
    restarted = torch.tensor([1, 4])
    seen = [g.clone() for g in first]
    for t in range(15, len(seen)):
        seen[t][restarted] = other[t - 15][restarted]
    binned, hull = GridHistory(depth=8, carry=True, bins=8), GridHistory(depth=8, carry=True)
    position = torch.rand(12, 2, generator=torch.Generator().manual_seed(0)) * 4
    near, cells = _near(position, 4), {"binned": 0, "hull": 0}
    for t, grid in enumerate(seen[:-3]):
        for name, history in (("binned", binned), ("hull", hull)):
            if t == 15:
                history.restart(restarted)
            history.update(grid)
            bounds = history.bounds_around(position, (1, 2, 3), cell_size=0.1, reach=4, exempt_own_cell=False)
            for k, bound in enumerate(bounds, 1):
                escaped = (seen[t + k] > 0.5) & near & ~bound
                if t < 15 <= t + k:  # no bound foresees a restart
                    escaped[restarted] = False
                assert not escaped.any(), f"an obstacle left the {name} {k}-step bound at t={t}"
                cells[name] += int(bound.sum()) if t >= 10 else 0
    assert isinstance(binned._tracks, BinnedTracks) and binned._tracks.carried.float().mean() > 0.5
    assert cells["binned"] < cells["hull"]


def _one_obstacle(velocity: tuple[float, float], steps: int) -> list[torch.Tensor]:
    centre, v = torch.tensor([[[2.03, 1.57]]]), torch.tensor([[velocity]])
    active = torch.ones(1, 1, dtype=torch.bool)
    grids = []
    for _ in range(steps):
        grids.append(rasterise(centre, active, 40, 0.1))
        centre, v = move_obstacles(centre, v, 0.1, 4.0)
    return grids


def test_carried_boxes_hold_the_obstacle_through_a_reflection():
    grids = _one_obstacle((0.9, 0.35), steps=30)  # reaches the border and comes back
    tracks = None
    for t in range(8, len(grids) - 1):
        tracks = track_binned(grids[t - 7 : t + 1], prior=tracks)
        (bound,) = tracks.bound((1,))
        assert (grids[t + 1] > 0.5)[~bound].sum() == 0, f"the obstacle left the carried bound at t={t}"


def test_a_prior_of_one_hull_per_source_is_not_carried():
    grids = moving_grids(1.0, batch=2, steps=6, seed=3)
    tracks = track_binned(grids[1:5], prior=track(grids[:4]))
    assert tracks.cells.shape[0] > 0 and not tracks.carried.any()


def test_the_rows_of_binned_tracks_are_the_tracks_of_those_robots():
    grids = moving_grids(1.0, batch=4, steps=10, seed=3)
    tracks = None
    for t in range(3, 9):
        tracks = track_binned(grids[t - 3 : t + 1], prior=tracks)
    mask = torch.tensor([True, False, True, False])
    part = tracks.rows(mask)
    assert isinstance(part, BinnedTracks) and part.batch == 2
    assert all(a.equal(b[mask]) for a, b in zip(part.bound((1, 2)), tracks.bound((1, 2)), strict=True))


@pytest.mark.parametrize("bins", [0, 2.5, True])
def test_a_bad_bins_names_it(bins):
    with pytest.raises(ValueError, match="bins"):
        GridHistory(depth=8, bins=bins)
    with pytest.raises(ValueError, match="bins"):
        track_binned(moving_grids(1.0, batch=1, steps=2, seed=3), bins=bins)


def test_a_binned_planner_decides_each_robots_episode_on_its_own():
    """Followed only while running (``keep``) or handed every robot every step, the same episodes."""

    class WholeBatch:
        def __init__(self, policy) -> None:
            self.policy = policy

        def reset(self, batch_size=None):
            self.policy.reset(batch_size)

        def act(self, grid, position, target):
            return self.policy.act(grid, position, target)

    config = NavConfig(moving=True, v_max=1.0)
    narrow = rollout(NavTask(config, seed=5), TrackedPlanner(track_bins=8), 12, record_obstacles=False)
    whole = rollout(NavTask(config, seed=5), WholeBatch(TrackedPlanner(track_bins=8)), 12, record_obstacles=False)
    assert torch.equal(narrow.outcome, whole.outcome) and torch.equal(narrow.path, whole.path)
