"""tracked(): motion hypotheses tested against a longer run of grids, a sound bound that a longer
history makes smaller."""

from __future__ import annotations

import pytest
import torch

import aenav.shield.tracked as tracked_module
from aenav.evaluation.rollout import rollout
from aenav.planners import PredictivePlanner, StraightLine, TrackedPlanner
from aenav.planners.predictive import HORIZON
from aenav.shield import SafetyShield
from aenav.shield.binned import track_binned
from aenav.shield.filter import TRACK_STEPS
from aenav.shield.history import GridHistory, reach_in_cells
from aenav.shield.reachable import reachable
from aenav.shield.tracked import _EPS, _consistent, _Past, _refine, _split, summed, track, tracked
from aenav.task import NavConfig, NavTask
from tests.helpers import cells_near, moving_grids, one_obstacle_grids


def _grids(v_max: float, batch: int = 24, steps: int = 24) -> list[torch.Tensor]:
    return moving_grids(v_max, batch=batch, steps=steps, seed=3)


@pytest.mark.parametrize("v_max", [0.25, 1.0])
@pytest.mark.parametrize("depth", [5, 10])
def test_every_obstacle_stays_inside_the_bound(v_max, depth):
    """The task's own dynamics (straight lines, reflections, passing through each other), from the
    first grid on (a history shorter than ``depth`` while it fills)."""
    grids = _grids(v_max)
    for t in range(len(grids) - 3):
        bounds = tracked(grids[max(0, t + 1 - depth) : t + 1], (1, 2, 3))
        for k, bound in enumerate(bounds, 1):
            assert not ((grids[t + k] > 0.5) & ~bound).any(), f"an obstacle left the {k}-step bound at t={t}"


@pytest.mark.parametrize("velocity", [(0.83, -0.41), (0.3, 0.6)])
def test_a_longer_history_pins_a_fast_obstacle_down(velocity):
    grids = one_obstacle_grids(velocity)
    three = reachable(grids[6:9], 3)
    longer = tracked(grids[1:9], (3,))[0]
    assert (grids[11] > 0.5)[~longer].sum() == 0
    assert longer.sum() < three.sum()


def test_the_consistency_test_reads_each_older_frame_where_the_box_puts_its_obstacle():
    """A box is kept iff it is under the speed limit and, for every frame j steps back while no
    reflection can lie between, some cell of where it puts the obstacle then is occupied: the batched
    test (summed tables, one gather of every corner) against that rule read off the frames box by box,
    in the same float arithmetic."""
    gen = torch.Generator().manual_seed(4)
    n, history = 12, 5
    frames = torch.rand(history + 1, 2, n, n, generator=gen) < 0.3  # oldest first, 2 robots
    cells = frames[-1].nonzero()
    m = len(cells)
    place = torch.rand(m, 2, 1, generator=gen) * torch.tensor([1.0, 0.9])[None, :, None]  # some wide, some narrow
    place = torch.cat((place, place + torch.rand(m, 2, 1, generator=gen) * 0.2), -1)
    vel = torch.rand(m, 2, 1, generator=gen) * 2.4 - 1.2
    vel = torch.cat((vel, vel + torch.rand(m, 2, 1, generator=gen) * 0.5), -1)
    boxes = torch.cat((place, vel), -1).flatten(1)  # [M, 8]: per axis place lo, hi, velocity lo, hi
    past = _Past(torch.stack([summed(f) for f in frames[:-1]]), n, boxes.dtype)
    kept = _consistent(cells[:, 1:, None].to(boxes.dtype), past.base(cells), boxes, past, 1.0)
    for k in range(m):
        b, here = cells[k, 0], cells[k, 1:].to(boxes.dtype)
        box = boxes[k].view(2, 4)
        lo_v, hi_v = box[:, 2], box[:, 3]
        slowest = torch.where((lo_v <= 0) & (hi_v >= 0), 0.0, torch.minimum(lo_v.abs(), hi_v.abs()))
        ok = bool(slowest.square().sum() <= 1.0 + _EPS)
        for j in range(1, history + 1):
            back = torch.tensor(-float(j))
            lo, hi = (here + box[:, 0]) + box[:, 3] * back, (here + box[:, 1]) + box[:, 2] * back
            if not bool(((lo > _EPS) & (hi < n - _EPS)).all()):
                break  # a reflection may lie between: this frame and the older ones say nothing
            first = (lo - _EPS).floor().long().clamp(0, n - 1)
            last = (hi + _EPS).floor().long().clamp(0, n - 1)
            ok &= bool(frames[history - j, b, first[0] : last[0] + 1, first[1] : last[1] + 1].any())
        assert bool(kept[k]) == ok, f"box {k}"
    assert 0 < int(kept.sum()) < m  # the rule keeps some boxes and drops others here


@pytest.mark.parametrize("passes", ["one pass", "passes of 7 parents"])
@pytest.mark.parametrize("axis", [0, 1])
def test_refine_keeps_the_children_that_the_box_by_box_test_keeps(axis, passes, monkeypatch):
    """The trackers' hot loop computes per parent what its 16 children share: it must keep exactly
    the children that :func:`_split` and :func:`_consistent` keep, in their order and bit for bit,
    near the border (reflections), at the speed limit and far from both; in one pass or in several."""
    if passes != "one pass":
        monkeypatch.setattr(tracked_module, "REFINE_PARENTS", 7)
    gen = torch.Generator().manual_seed(5 + axis)
    n, history = 12, 6
    frames = torch.rand(history + 1, 3, n, n, generator=gen) < 0.35
    cells = frames[-1].nonzero()
    m = len(cells)
    place = torch.rand(m, 2, 1, generator=gen) * 0.8
    place = torch.cat((place, place + torch.rand(m, 2, 1, generator=gen) * 0.2), -1)
    vel = torch.rand(m, 2, 1, generator=gen) * 2.0 - 1.0
    vel = torch.cat((vel, vel + torch.rand(m, 2, 1, generator=gen) * 0.8), -1)
    parents = torch.cat((place, vel), -1).flatten(1)
    past = _Past(torch.stack([summed(f) for f in frames[:-1]]), n, parents.dtype)
    here, base = cells[:, 1:, None].to(parents.dtype), past.base(cells)
    children = _split(parents, axis)
    keep = _consistent(here.repeat_interleave(16, 0), base.repeat_interleave(16, 0), children, past, 1.0)
    parent, kept = _refine(parents, axis, here, base, past, 1.0)
    assert torch.equal(parent, keep.nonzero().squeeze(1) // 16)
    assert torch.equal(kept, children[keep])
    assert 0 < len(kept) < len(children)


def test_frames_all_occupied_allow_every_motion_under_the_speed_limit():
    now = torch.zeros(1, 12, 12)
    now[0, 6, 6] = 1.0
    bound = tracked([torch.ones(1, 12, 12), torch.ones(1, 12, 12), now], (1, 2))
    assert bound[0][0].nonzero().tolist() == [[r, c] for r in (5, 6, 7) for c in (5, 6, 7)]
    assert bound[1][0, 4:9, 4:9].all() and bound[1].sum() == 25  # two steps: two cells per axis at most


def test_sources_leave_other_obstacles_out():
    grids = _grids(1.0, batch=4)
    near = torch.zeros(4, 40, 40, dtype=torch.bool)
    near[:, :20] = True
    part, whole = tracked(grids[:6], (1,), sources=near)[0], tracked(grids[:6], (1,))[0]
    assert (part <= whole).all() and part.sum() < whole.sum()
    # an obstacle in rows 0-18 one step later was in rows 0-19 (a source) before
    assert not ((grids[6] > 0.5) & ~part)[:, :19].any()


@pytest.mark.parametrize(
    "kwargs, match",
    [({"steps": (0,)}, "steps"), ({"steps": (1,), "speed": 1.5}, "speed"), ({"steps": (1,), "levels": -1}, "levels")],
)
def test_bad_arguments_name_themselves(kwargs, match):
    with pytest.raises(ValueError, match=match):
        tracked([torch.zeros(1, 5, 5)], **kwargs)


def test_a_deeper_history_remembers_more_grids_and_bounds_soundly():
    with pytest.raises(ValueError, match="depth"):
        GridHistory(depth=2)
    with pytest.raises(ValueError, match="carry"):
        GridHistory(depth=8, carry="yes")
    grids = _grids(1.0, batch=8, steps=12)
    history = GridHistory(depth=6)
    position = torch.full((8, 2), 2.0)
    for t, grid in enumerate(grids[:-1]):
        history.update(grid)
        assert len(history.frames) == min(t + 1, 6)
        if t >= 3:
            (bound,) = history.bounds_around(position, (1,), cell_size=0.1, reach=4, exempt_own_cell=False)
            near = torch.zeros(40, 40, dtype=torch.bool)
            near[16:25, 16:25] = True  # the cells within reach of the robots' cell (20, 20)
            assert not ((grids[t + 1] > 0.5) & near & ~bound).any()
    history.restart(torch.tensor([1, 4]))
    history.update(grids[-1], rows=torch.tensor([1, 4]))
    assert len(history.frames) == 6 and history.frames[0][1].eq(1).all()


def test_the_planner_and_the_shield_take_a_depth():
    task = NavTask(NavConfig(moving=True), seed=2)
    state = task.reset(6)
    for policy in (PredictivePlanner(depth=8), SafetyShield(PredictivePlanner(), depth=8),
                   SafetyShield(PredictivePlanner(), depth=8, carry=True, track_radius=8),
                   PredictivePlanner(depth=8, carry=True, track_radius=12)):  # fmt: skip
        policy.reset(6)
        for _ in range(10):
            heading = policy.act(state.grid, state.position, state.target)
            assert heading.shape == (6,) and heading.isfinite().all()
            state, _ = task.step(state, heading)


def test_a_wider_track_radius_changes_only_what_is_carried():
    """Speeds are under a cell per step, so obstacles beyond the radius that a call needs cannot reach
    its bounds: without carry a wider radius leaves them as they are; with it, they stay sound."""
    with pytest.raises(ValueError, match="track_radius"):
        GridHistory(depth=8, track_radius=-1)
    grids = _grids(1.0, batch=8, steps=16)
    position = torch.rand(8, 2, generator=torch.Generator().manual_seed(1)) * 4
    histories = {(carry, radius): GridHistory(depth=8, carry=carry, track_radius=radius)
                 for carry in (False, True) for radius in (None, 12)}  # fmt: skip
    near = cells_near(position, 4)
    for t, grid in enumerate(grids[:-3]):
        bounds = {}
        for key, history in histories.items():
            history.update(grid)
            bounds[key] = history.bounds_around(position, (1, 2, 3), cell_size=0.1, reach=4, exempt_own_cell=False)
            for k, bound in enumerate(bounds[key], 1):
                assert not ((grids[t + k] > 0.5) & near & ~bound).any(), f"{key}: left the {k}-step bound at t={t}"
        for a, b in zip(bounds[False, None], bounds[False, 12], strict=True):
            assert torch.equal(a, b)
    assert histories[True, 12].subset(torch.tensor([0, 3])).track_radius == 12


@pytest.mark.parametrize("explicit", [False, True])
def test_the_shield_at_the_planners_track_radius_bounds_the_first_step_as_the_planner_does(explicit):
    """Carried, the bound depends on which obstacles are tracked: at the planner's radius (9 cells at 40×40,
    ``reach_in_cells(3) + 3 + 1``) the shield's one-step bound near each robot is the planner's own. The
    default shield tracks that far (``track_steps``: the planner's horizon)."""
    assert TRACK_STEPS == HORIZON
    task = NavTask(NavConfig(moving=True), seed=4)
    state = task.reset(12)
    planner = TrackedPlanner()
    radius = dict(track_radius=reach_in_cells(3, 0.1, 0.1) + 3 + 1, track_steps=None) if explicit else {}
    shield = SafetyShield(planner, depth=8, carry=True, **radius) if explicit else SafetyShield(planner)
    shield.reset(12)
    seen, bounds = {}, shield._bounds

    def spy(task, position):
        seen["near"], later = bounds(task, position)
        return seen["near"], later

    shield._bounds = spy
    for t in range(14):
        heading = shield.act(state.grid, state.position, state.target)
        if t >= 3:  # four grids: the tracked bound begins
            close = cells_near(state.position, 2) & planner.history.moving[:, None, None]
            assert torch.equal(seen["near"] & close, planner.searched[0].bool() & close), f"t={t}"
        state, _ = task.step(state, heading)


@pytest.mark.parametrize("bins", [None, 8])
@pytest.mark.parametrize("v_max", [0.5, 1.0])
def test_hypotheses_carried_from_grid_to_grid_stay_sound(v_max, bins):
    """The history carries each source's hull to the next grid (reflections and robots' restarts
    included: robots 1 and 4 start other episodes halfway), and refines most sources twice, not
    eight times. So do boxes per velocity bin (``bins``, :mod:`aenav.shield.binned`)."""
    first, other = _grids(v_max, batch=12, steps=30), moving_grids(v_max, batch=12, steps=30, seed=9)
    restarted = torch.tensor([1, 4])
    seen = [g.clone() for g in first]
    for t in range(15, len(seen)):
        seen[t][restarted] = other[t - 15][restarted]
    history = GridHistory(depth=8, carry=True, track_bins=bins)
    position = torch.rand(12, 2, generator=torch.Generator().manual_seed(0)) * 4
    near, carried = cells_near(position, 4), []
    for t, grid in enumerate(seen[:-3]):
        if t == 15:
            history.restart(restarted)
        history.update(grid)
        bounds = history.bounds_around(position, (1, 2, 3), cell_size=0.1, reach=4, exempt_own_cell=False)
        for k, bound in enumerate(bounds, 1):
            escaped = (seen[t + k] > 0.5) & near & ~bound
            if t < 15 <= t + k:  # no bound foresees a restart
                escaped[restarted] = False
            assert not escaped.any(), f"an obstacle left the {k}-step bound at t={t}"
        if t >= 3:  # four grids: the longer history's hypotheses begin
            carried.append(history._tracks.carried.float().mean())
    assert min(carried[6:]) > 0.5  # robots that stand still keep nearly every source's hull


@pytest.mark.parametrize("bins", [None, 8])
def test_a_carried_hull_holds_the_obstacle_through_a_reflection(bins):
    """One hull per source, or boxes per velocity bin (:mod:`aenav.shield.binned`), carried alike."""
    grids = one_obstacle_grids((0.9, 0.35), steps=30)  # reaches the border and comes back
    tracks = None
    for t in range(8, len(grids) - 1):
        tracks = (track if bins is None else track_binned)(grids[t - 7 : t + 1], prior=tracks)
        (bound,) = tracks.bound((1,))
        assert (grids[t + 1] > 0.5)[~bound].sum() == 0, f"the obstacle left the carried bound at t={t}"


def test_track_rejects_prior_and_tables_that_do_not_fit():
    grids = _grids(1.0, batch=4, steps=6)
    with pytest.raises(ValueError, match="prior"):
        track(grids[:4], prior=track(grids[:3]).rows(torch.tensor([True, True, False, True])))
    with pytest.raises(ValueError, match="tables"):
        track(grids[:4], tables=[summed(grids[0])])


def test_a_prior_that_tracked_nothing_starts_every_source_afresh():
    grids = _grids(1.0, batch=2, steps=6)
    nothing = track(grids[:4], sources=torch.zeros(2, 40, 40, dtype=torch.bool))
    tracks = track(grids[1:5], prior=nothing)
    assert tracks.cells.shape[0] > 0 and not tracks.carried.any()
    assert all(a.equal(b) for a, b in zip(tracks.bound((1, 2)), tracked(grids[1:5], (1, 2)), strict=True))


def test_the_tracked_shield_changes_no_step_on_static_maps():
    """A grid that never changes is checked as it is, so the default shield and the three-grid one
    (``depth=3``) turn the same steps: static and MovingAI figures do not depend on the tracking."""
    task = NavTask(NavConfig(), seed=5)
    state = task.reset(64)
    tracked, plain = SafetyShield(StraightLine()), SafetyShield(StraightLine(), depth=3)
    tracked.reset(64), plain.reset(64)
    turned = 0
    for _ in range(12):
        heading = tracked.act(state.grid, state.position, state.target)
        assert torch.equal(heading, plain.act(state.grid, state.position, state.target))
        turned += int((heading != StraightLine().act(state.grid, state.position, state.target)).sum())
        state, _ = task.step(state, heading)
    assert turned > 0  # the shield did act on these episodes


@pytest.mark.parametrize("value", [0, -2, 1.5, True])
def test_a_bad_track_steps_names_it(value):
    with pytest.raises(ValueError, match="track_steps"):
        SafetyShield(StraightLine(), track_steps=value)


@pytest.mark.parametrize("value", [0, -2, 1.5, True])
def test_a_bad_track_bins_names_it(value):
    for make in (lambda: SafetyShield(StraightLine(), track_bins=value), lambda: TrackedPlanner(track_bins=value)):
        with pytest.raises(ValueError, match="track_bins"):
            make()


@pytest.mark.parametrize(("v_max", "bins"), [(0.5, None), (1.0, None), (1.0, 8)])
def test_a_shield_takes_its_planners_tracks_and_bounds_and_steers_as_if_it_made_them(v_max, bins, monkeypatch):
    """Around a tracked planner the shield tracks the same obstacles in the same grids from the same
    cells, nearer than the planner looks, so it takes the planner's tracks and bounds (one ``track`` and
    one reachable bound per decision, not two) and every episode is the one it would be with its own:
    robots that finish early (``keep``) included. So does a shield binned as its planner is."""
    taken = []
    peers = GridHistory._peers_call

    def spy(self, call):
        made = peers(self, call)
        # (the shield's history, took its peer's tracks, took its peer's bounds)
        taken.append((self.peer is not None, bool(made and made["tracks"]), bool(made and made["out"])))
        return made

    monkeypatch.setattr(GridHistory, "_peers_call", spy)
    episodes = {}
    for shared in (True, False):
        shield = SafetyShield(TrackedPlanner(track_bins=bins), track_bins=bins)
        assert shield.history.peer is shield.policy.history
        if not shared:
            shield.history.peer = None
        taken.clear()
        episodes[shared] = rollout(NavTask(NavConfig(moving=True, v_max=v_max), seed=11), shield, 24)
        if shared:  # every call of the shield's takes the planner's bounds; the planner (no peer) makes them
            shields = [t for t in taken if t[0]]
            assert taken and len(shields) == len(taken) // 2 and all(t[2] for t in shields)
            assert sum(t[1] for t in shields) > len(shields) // 2  # tracks too, once eight grids are seen
    a, b = episodes[True], episodes[False]
    assert torch.equal(a.path, b.path) and torch.equal(a.outcome, b.outcome) and torch.equal(a.steps, b.steps)
    assert (a.steps < a.steps.max()).any()  # some episodes ended while others went on


def test_a_peers_bounds_cut_to_a_shorter_reach_are_the_bounds_a_history_makes():
    """Taken or made, the bounds are the same, whichever grids (fewer than three to eight) they see;
    looking further than the peer did, or from other cells, they are made afresh."""
    grids = _grids(1.0, batch=6, steps=10)
    position = torch.rand(6, 2, generator=torch.Generator().manual_seed(3)) * 4
    alone, with_peer, peer = (GridHistory(depth=8, carry=True) for _ in range(3))
    with_peer.peer = peer
    made_afresh = []
    own = with_peer._reachable_around
    with_peer._reachable_around = lambda *args: made_afresh.append(True) or own(*args)
    for step, grid in enumerate(grids):
        for history in (peer, alone, with_peer):
            history.update(grid)
        where, reach = (position, 3) if step < 7 else (position, 5) if step == 7 else (position.flip(0), 3)
        peer.bounds_around(position, (1, 2, 3), cell_size=0.1, reach=4)
        # the obstacles the peer tracks (the shield's track_steps: SafetyShield._bounds)
        made = alone.bounds_around(where, (1, 2), cell_size=0.1, reach=reach, track_radius=8)
        made_afresh.clear()
        took = with_peer.bounds_around(where, (1, 2), cell_size=0.1, reach=reach, track_radius=8)
        assert all(torch.equal(x, y) for x, y in zip(made, took, strict=True))
        assert made_afresh == ([] if step < 7 else [True])


def test_a_peer_that_saw_other_grids_is_not_taken():
    grids, other = _grids(1.0, batch=6, steps=8), _grids(0.5, batch=6, steps=8)
    position = torch.rand(6, 2, generator=torch.Generator().manual_seed(2)) * 4
    alone, with_peer, peer = (GridHistory(depth=8, carry=True) for _ in range(3))
    with_peer.peer = peer
    for grid, seen in zip(grids, other, strict=True):
        bounds = []
        for history, shown in ((peer, seen), (alone, grid), (with_peer, grid)):
            history.update(shown)
            bounds.append(history.bounds_around(position, (1, 2), cell_size=0.1, reach=3))
        assert all(torch.equal(x, y) for x, y in zip(bounds[1], bounds[2], strict=True))
    assert with_peer._tracks is not peer._tracks
