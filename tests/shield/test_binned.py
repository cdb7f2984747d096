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
from tests.helpers import moving_grids


@pytest.mark.parametrize("v_max", [0.5, 1.0])
def test_boxes_per_velocity_bin_paint_a_narrower_bound_than_one_hull(v_max):
    """On the same grids, the bounds of boxes per velocity bin hold fewer cells than those of one hull
    per source, once the carried boxes have seen a few grids (both are sound: test_tracked.py)."""
    grids = moving_grids(v_max, batch=12, steps=30, seed=3)
    binned, hull = GridHistory(depth=8, carry=True, track_bins=8), GridHistory(depth=8, carry=True)
    position = torch.rand(12, 2, generator=torch.Generator().manual_seed(0)) * 4
    cells = {"binned": 0, "hull": 0}
    for t, grid in enumerate(grids[:-3]):
        for name, history in (("binned", binned), ("hull", hull)):
            history.update(grid)
            bounds = history.bounds_around(position, (1, 2, 3), cell_size=0.1, reach=4, exempt_own_cell=False)
            cells[name] += sum(int(b.sum()) for b in bounds) if t >= 10 else 0
    assert isinstance(binned._tracks, BinnedTracks) and binned._tracks.carried.float().mean() > 0.5
    assert cells["binned"] < cells["hull"]


def test_a_prior_that_tracked_nothing_starts_every_source_afresh():
    grids = moving_grids(1.0, batch=2, steps=6, seed=3)
    nothing = track_binned(grids[:4], sources=torch.zeros(2, 40, 40, dtype=torch.bool))
    tracks = track_binned(grids[1:5], prior=nothing)
    assert tracks.cells.shape[0] > 0 and not tracks.carried.any()
    fresh = track_binned(grids[1:5])
    assert all(a.equal(b) for a, b in zip(tracks.bound((1, 2)), fresh.bound((1, 2)), strict=True))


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
    with pytest.raises(ValueError, match="track_bins"):
        GridHistory(depth=8, track_bins=bins)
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


def test_the_tracked_planners_and_the_shield_bin_by_default_and_one_hull_on_request():
    """levers/shield_bins/: the binned bound is the default; ``track_bins=None`` (``shield_hull:``) keeps one hull."""
    from aenav.evaluation.policies import load_policy
    from aenav.planners import TrackedPlanner
    from aenav.shield import SafetyShield
    from aenav.shield.binned import BINS

    shield = SafetyShield(TrackedPlanner())
    assert shield.history.track_bins == shield.policy.history.track_bins == BINS
    assert shield.history.peer is shield.policy.history  # the same bins: the planner's tracks are taken
    hull = load_policy("shield_hull:predictive_tracked", track_bins=None)[1]
    assert hull.history.track_bins is None and hull.policy.history.track_bins is None
    assert SafetyShield(TrackedPlanner(), depth=3).history.track_bins == BINS  # (three grids track nothing)


@pytest.mark.parametrize(("levels", "prior_levels", "bins"), [(8, 2, 8), (8, 0, 8), (3, 1, 3), (4, 6, 2), (1, 2, 8)])
def test_the_sources_from_scratch_refined_alone_keep_what_every_level_refining_all_would(
    monkeypatch, levels, prior_levels, bins
):
    """Where no carried source is refined, the sources from scratch are refined alone, one hull each: the
    same tracks, to the bit, as refining every source's boxes and merging them all at every level."""
    import aenav.shield.binned as binned

    grids = moving_grids(1.0, batch=3, steps=14, seed=5)

    def run():
        tracks, out = None, []
        for t in range(3, len(grids)):
            tracks = track_binned(grids[max(0, t - 7) : t + 1], levels=levels, prior=tracks,
                                  prior_levels=prior_levels, bins=bins)  # fmt: skip
            out.append(tracks)
        return out

    fast = run()
    monkeypatch.setattr(binned, "_alone_levels", lambda *_: range(0))
    every = run()
    assert any(t.carried.any() and not t.carried.all() for t in fast)  # carried and fresh sources together
    for a, b in zip(fast, every, strict=True):
        assert a.same_as(b)
