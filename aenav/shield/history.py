"""What a planner that only sees grids remembers of them: the last few, and whether each
robot's obstacles may move. The shield and the predictive planner share it, so both read a
grid's motion by the same rule."""

from __future__ import annotations

import math
from functools import partial

import torch

from aenav.shield.binned import track_binned
from aenav.shield.hidden import LIFE, Hidden, hide
from aenav.shield.reachable import reachable
from aenav.shield.tracked import LEVELS, PRIOR_LEVELS, Tracks, summed, track
from aenav.shield.walls import EARLY_AFTER, EARLY_RUN, RUN, wall_cells
from aenav.task.config import check_bool, check_int
from aenav.task.window import paste_around, window_around

SWITCHES = ("prior_levels", "warm_walls", "emerge", "hidden_life", "early_run")
"""The attributes of a :class:`GridHistory` that levers set after it is made: a subset keeps them, and a peer's tracks
are taken only where they are the same."""

_UNMADE = object()
"""What :attr:`GridHistory.walls` holds until it is first asked for after a grid."""


class GridHistory:
    """The last ``depth`` grids of a batch of episodes (oldest first), and per robot whether its
    obstacles may move: until its grid is seen to stay the same for ``settle`` steps in a row, and
    for the whole episode once it has changed. A grid of another shape starts a new batch. (A slow
    obstacle can stay in its cell for several steps, so ``settle = 1``, the shield's rule, can take
    a moving map for a still one.) With ``walls``, the cells it takes for walls (:mod:`aenav.shield.walls`)
    leave the longer history's motion sources and stay occupied in its bounds."""

    def __init__(self, settle: int = 1, depth: int = 3, levels: int = LEVELS, carry: bool = False,
                 track_radius: int | None = None, track_bins: int | None = None,
                 walls: int | None = None) -> None:  # fmt: skip
        check_int("settle", settle, minimum=1)
        check_int("depth", depth, minimum=3)
        check_int("levels", levels, minimum=0)
        check_bool("carry", carry)
        if track_radius is not None:
            check_int("track_radius", track_radius, minimum=0)
        if track_bins is not None:
            check_int("track_bins", track_bins, minimum=1)
        if walls is not None:
            check_int("walls", walls, minimum=1)
        self.settle, self.depth, self.levels, self.carry = settle, depth, levels, carry
        """``levels``: the refinements of the longer history's motion hypotheses (:func:`track`);
        ``carry``: each grid's hypotheses start from the last grid's, moved a step on (``prior``), where
        they can (False: from scratch at every grid)."""
        self.track_radius = track_radius
        """Cells around each robot whose obstacles the longer history tracks, at least (None: those
        that a call's bounds need). Wider costs more sources, but a carried hull then follows an
        obstacle from further away, so its bound is narrower by the time the obstacle comes near."""
        self.track_bins = track_bins
        """The longer history's hypotheses kept per velocity bin, ``track_bins`` per cell per step and axis, and
        carried box by box (:mod:`aenav.shield.binned`); None: one hull per source (:func:`track`)."""
        self.wall_after = walls
        """Grids of an episode after which its still runs are taken for walls (:func:`wall_cells`; None:
        never). They count only where the longer history tracks (``depth`` > 3)."""
        self._walls: torch.Tensor | object | None = None  # :attr:`walls` once made for the newest grid, else _UNMADE
        self._still: torch.Tensor | None = None  # [B, N, N]: occupied in every grid of the episode so far
        # [B, 2]: at some grid of the episode, no wall in its still cells (column 0) or no run of early_run (column
        # 1): none later either (they only shrink), so wall_cells is not made for them again by that rule (on the
        # paper's maps, for no robot after its first look)
        self._wall_free: torch.Tensor | None = None
        self._hidden: Hidden | None = None  # obstacles tracked into walls (:mod:`aenav.shield.hidden`)
        self._hidden_at: torch.Tensor | None = None  # [B]: grids seen when they were made
        self._hidden_for: torch.Tensor | None = None  # the newest frame they were made for
        self._emerged: Hidden | None = None  # the hidden boxes of the grid before that may have stepped out
        self.prior_levels = PRIOR_LEVELS  # the refinements of a carried hull (a lever may change it)
        self.warm_walls = True
        """Among :attr:`walls`, a source beside a wall may start from the carried hulls (its wall cells fed it
        nothing untracked: :func:`track`'s ``walls``); False: from scratch, as before (a lever may change it)."""
        self.emerge = True
        """Among :attr:`walls`, a source that a hidden obstacle may have stepped out into starts from its box
        (:func:`~aenav.shield.hidden.hide`'s second result; binned tracks only); False: from scratch (a lever may
        change it)."""
        self.hidden_life = LIFE
        """Among :attr:`walls`, the grids a hidden box is kept after it went in (:data:`~aenav.shield.hidden.LIFE`;
        a lever may change it)."""
        self.early_run = EARLY_RUN
        """Still cells in a run this long make walls from :data:`~aenav.shield.walls.EARLY_AFTER` grids of an episode
        on, before :attr:`wall_after` (None: not before it; a lever may change it)."""
        self.frames: list[torch.Tensor] = []
        self.moving: torch.Tensor | None = None
        self._changed: torch.Tensor | None = None
        self._seen: torch.Tensor | None = None  # [B]: grids seen this episode
        self._fresh: torch.Tensor | None = None  # [B]: restarted since the last grid
        self._tracks: Tracks | None = None  # the longer history's motion hypotheses, carried to the next grid
        self._tracks_at: torch.Tensor | None = None  # [B]: grids seen when they were made
        self._tables: dict[int, tuple[torch.Tensor, torch.Tensor]] = {}  # id(frame): (frame, its summed table)
        self.peer: GridHistory | None = None
        """Another history that sees the same grids first (the planner a shield wraps): where its last
        :meth:`bounds_around` had the inputs that this one's would have, its tracks (and bounds) are taken,
        not made again."""
        self._made: dict | None = None  # the last bounds_around call's inputs and results, for a peer to take
        self.hidden_bounds: list[torch.Tensor] | None = None
        """Per step of the last :meth:`bounds_around`, where the obstacles tracked into walls may be (None: none)."""
        self._target: torch.Tensor | None = None  # [B, 2]: the targets last handed to restart_new_targets

    def reset(self) -> None:
        self.frames, self.moving, self._changed, self._seen, self._fresh = [], None, None, None, None
        self._walls, self._still, self._wall_free = None, None, None
        self._hidden = self._hidden_at = self._hidden_for = self._emerged = None
        self._tracks, self._tracks_at, self._tables, self._made = None, None, {}, None
        self._target = None

    def restart_new_targets(self, target: torch.Tensor) -> None:
        """Robots whose target ``[B, 2]`` differs from the last call's start new episodes (:meth:`restart`), as
        :class:`aenav.Policy`'s memories do: a planner or shield kept across episodes without a reset then does not
        read a robot's new map as its old one's. Where every robot's target changed, all start afresh, as after
        :meth:`reset` (no placeholder grids to test motion against)."""
        if self._target is not None and self._target.shape == target.shape and self.frames:
            # a robot its caller restarted (restart: its target unknown, NaN) is not restarted again
            rows = ((self._target != target).any(-1) & ~self._target.isnan().any(-1)).nonzero().squeeze(1)
            if len(rows) == len(target):
                self.reset()
            elif len(rows):
                self.restart(rows)
        self._target = target.clone()

    def state_dict(self) -> dict:
        """What the history holds (a training checkpoint of a shielded env saves it)."""
        return {"frames": [f.cpu() for f in self.frames], "moving": self.moving, "changed": self._changed,
                "seen": self._seen, "fresh": self._fresh, "still": self._still}  # fmt: skip

    def load_state_dict(self, state: dict, device: torch.device | str = "cpu") -> None:
        self._tracks = self._tracks_at = None  # not saved: the next bound starts its hypotheses afresh
        self.frames = [f.to(device) for f in state["frames"]]
        keys = ("moving", "changed", "seen", "fresh", "still")
        self.moving, self._changed, self._seen, self._fresh, self._still = (
            None if state.get(k) is None else state[k].to(device) for k in keys
        )
        if self._still is None and self.frames:  # saved before walls were inferred: still since the newest grid
            self._still = self.frames[-1] > 0.5
        self._wall_free = None if self._seen is None else _no_free(self._seen)
        self._walls = _UNMADE

    @property
    def seen(self) -> torch.Tensor:
        """``[B]``: grids seen in each robot's current episode (the newest ``min(seen, depth)`` of
        :attr:`frames` are its own; older ones, after a restart, are placeholders)."""
        if self._seen is None:
            raise ValueError("no grid seen yet: call update first")
        return self._seen

    def keep(self, mask: torch.Tensor) -> None:
        """Go on with the robots of ``mask`` ``[B]`` only (the others' episodes are over)."""
        self.frames = [f[mask] for f in self.frames]
        if self._target is not None and len(self._target) == len(mask):
            self._target = self._target[mask]
        if self.moving is not None:
            self.moving, self._changed = self.moving[mask], self._changed[mask]
            self._seen, self._fresh, self._still = self._seen[mask], self._fresh[mask], self._still[mask]
            self._wall_free = self._wall_free[mask]
            self._walls = _UNMADE
        if self._tracks is not None:
            self._tracks, self._tracks_at = self._tracks.rows(mask), self._tracks_at[mask]
        if self._hidden_at is not None:
            self._hidden = None if self._hidden is None else self._hidden.rows(mask)
            self._emerged = None if self._emerged is None else self._emerged.rows(mask)
            self._hidden_at, self._hidden_for = self._hidden_at[mask], self.frames[-1] if self.frames else None

    def restart(self, rows: torch.Tensor) -> None:
        """New episodes for the robots ``rows`` (indices) while the others go on (an env's partial
        reset): they forget their grids. Their older frames become all occupied, which allows every
        motion, so the bounds are those of no history until they have seen grids of their own."""
        if not self.frames:
            return
        self.frames = [f.index_fill(0, rows, 1.0) for f in self.frames]
        if self._target is not None and len(self._target) == len(self._seen):
            self._target = self._target.index_fill(0, rows, float("nan"))
        self._changed, self._seen = self._changed.index_fill(0, rows, False), self._seen.index_fill(0, rows, 0)
        self._fresh = self._fresh.index_fill(0, rows, True)
        self._walls = _UNMADE

    def update(self, grid: torch.Tensor, rows: torch.Tensor | None = None) -> torch.Tensor:
        """Remember ``grid`` ``[B, N, N]``; returns ``moving`` ``[B]``. With ``rows`` (indices),
        only those robots see ``grid[rows]`` (the others' memory stays as it is: an env's partial
        reset, where only restarted episodes have a new grid) and ``moving[rows]`` is returned."""
        if rows is not None and self.frames and self.frames[-1].shape == grid.shape:
            return self._update_rows(grid, rows)
        if rows is not None:  # no batch to update part of: all start here
            return self.update(grid)[rows]
        if not self.frames or self.frames[-1].shape != grid.shape:  # a new batch of episodes
            batch, device = grid.shape[0], grid.device
            self._tracks, self._tracks_at, self._tables = None, None, {}
            self.frames, self.moving = [], torch.ones(batch, dtype=torch.bool, device=device)
            self._seen = torch.zeros(batch, dtype=torch.long, device=device)
            self._changed = torch.zeros(batch, dtype=torch.bool, device=device)
            self._still = grid > 0.5
            self._wall_free = _no_free(self._seen)
        else:
            differs = (self.frames[-1] != grid).flatten(1).any(1) & ~self._fresh
            self._changed = self._changed | differs
            self.moving = self._changed | (self._seen < self.settle)
            occupied = grid > 0.5
            self._still = torch.where(self._fresh[:, None, None], occupied, self._still & occupied)
            self._wall_free = self._wall_free & ~self._fresh[:, None]
        self._seen = self._seen + 1
        self._fresh = torch.zeros_like(self._changed)
        self.frames = [*self.frames[1 - self.depth :], grid.clone()]
        self._walls = _UNMADE
        return self.moving

    @property
    def still(self) -> torch.Tensor | None:
        """``[B, N, N]`` bool: where :attr:`walls` has some, the cells occupied in every grid of the episode so
        far (walls, the pieces too short to be taken for one, and obstacles standing still), else None: what a
        route among the walls goes around."""
        walls = self.walls
        return None if walls is None else self._still & walls.flatten(1).any(1)[:, None, None]

    @property
    def walls(self) -> torch.Tensor | None:
        """``[B, N, N]`` bool: the cells taken for walls (:func:`wall_cells`) around the robots whose obstacles
        move and that have seen :attr:`wall_after` grids (or :data:`~aenav.shield.walls.EARLY_AFTER`, where a run of
        :attr:`early_run` makes them walls), or None where there are none. Made when first asked for after each grid
        (the bounds ask only where obstacles move)."""
        if self._walls is _UNMADE:
            self._walls = None
            if self.wall_after is not None and self._seen is not None and self.depth > 3:
                looked = self.moving & ~self._fresh
                old = (self._seen >= self.wall_after) & looked & ~self._wall_free[:, 0]
                walls = None
                if bool(old.any()):
                    walls = self._wall_cells(old)
                    self._found_free(0, old, walls)  # for good: a run of RUN is the last rule
                if self.early_run is not None:
                    early = (self._seen >= EARLY_AFTER) & (self._seen < self.wall_after) & looked
                    early &= ~self._wall_free[:, 1]
                    if bool(early.any()):
                        soon = self._wall_cells(early, gate=self.early_run)
                        self._found_free(1, early, soon)  # till wall_after: no run of early_run comes later
                        walls = soon if walls is None else walls | soon
                self._walls = walls if walls is not None and bool(walls.any()) else None
        return self._walls

    def _wall_cells(self, looked: torch.Tensor, gate: int = RUN) -> torch.Tensor:
        """:func:`wall_cells` of the robots ``looked`` ``[B]`` (none for the others), made of their rows alone: its
        windows cost per robot looked at, and a batch's robots come to a rule's first grid a few at a time."""
        walls = torch.zeros_like(self._still)
        walls[looked] = wall_cells(self._still[looked], gate=gate)
        return walls

    def _found_free(self, rule: int, looked: torch.Tensor, walls: torch.Tensor) -> None:
        """Mark the robots ``looked`` at whose ``walls`` by ``rule`` (a column of :attr:`_wall_free`) are none."""
        self._wall_free[:, rule] |= looked & ~walls.flatten(1).any(1)

    def _update_rows(self, grid: torch.Tensor, rows: torch.Tensor) -> torch.Tensor:
        # Missing older frames are all occupied: the bound of no history, as after a restart.
        frames = [torch.ones_like(grid)] * (self.depth - len(self.frames)) + self.frames
        shifted = [*frames[1:], frames[-1]]
        self.frames = [f.index_copy(0, rows, s[rows]) for f, s in zip(frames, shifted, strict=True)]
        self.frames[-1] = self.frames[-1].index_copy(0, rows, grid[rows])
        differs = (frames[-1][rows] != grid[rows]).flatten(1).any(1) & ~self._fresh[rows]
        changed = self._changed[rows] | differs
        seen = self._seen[rows] + 1
        moving = changed | (seen - 1 < self.settle)
        self._changed = self._changed.index_copy(0, rows, changed)
        self._seen = self._seen.index_copy(0, rows, seen)
        self.moving = self.moving.index_copy(0, rows, moving)
        occupied = grid[rows] > 0.5
        still = torch.where(self._fresh[rows, None, None], occupied, self._still[rows] & occupied)
        self._still = self._still.index_copy(0, rows, still)
        # the restarted robots' (those of rows among them) afresh
        self._wall_free = self._wall_free & ~self._fresh[:, None]
        self._fresh = self._fresh.index_fill(0, rows, False)
        self._walls = _UNMADE
        return moving

    def subset(self, rows: torch.Tensor) -> GridHistory:
        """The memory of the robots ``rows`` alone (a view for planning part of the batch)."""
        part = GridHistory(self.settle, self.depth, self.levels, self.carry, self.track_radius, self.track_bins,
                           self.wall_after)  # fmt: skip
        for name in SWITCHES:
            setattr(part, name, getattr(self, name))
        part.frames = [f[rows] for f in self.frames]
        if self.moving is not None:
            part.moving, part._changed = self.moving[rows], self._changed[rows]
            part._seen, part._fresh, part._still = self._seen[rows], self._fresh[rows], self._still[rows]
            part._wall_free = self._wall_free[rows]
            part._walls = _UNMADE
        ascending = len(rows) == len(set(rows.tolist())) and bool((rows[1:] > rows[:-1]).all())  # once each
        if self._tracks is not None and ascending:
            mask = torch.zeros_like(self._tracks_at, dtype=torch.bool).index_fill(0, rows, True)
            part._tracks, part._tracks_at = self._tracks.rows(mask), self._tracks_at[rows]
        if self._hidden_at is not None and ascending:
            mask = torch.zeros_like(self._hidden_at, dtype=torch.bool).index_fill(0, rows, True)
            part._hidden = None if self._hidden is None else self._hidden.rows(mask)
            part._emerged = None if self._emerged is None else self._emerged.rows(mask)
            part._hidden_at = self._hidden_at[rows]
            part._hidden_for = part.frames[-1] if self._hidden_for is self.frames[-1] else None
        return part

    def bounds_around(self, position: torch.Tensor, steps: tuple[int, ...], *, cell_size: float, reach: int,
                      exempt_own_cell: bool = True, track_radius: int | None = None,
                      hidden: bool = True) -> list[torch.Tensor]:  # fmt: skip
        """``[B, N, N]`` bool per entry of ``steps``: where obstacles can be that many steps after
        the newest grid (:func:`reachable`), within ``reach`` cells of each robot (False beyond,
        where no planned step goes). Computed on windows around the robots, wide enough for the
        history and the prediction; ``exempt_own_cell`` frees the robot's cell in the first bound
        (it is already there: it must be free to leave). With more than three grids remembered, the
        bound is also intersected with the longer history's (:func:`~aenav.shield.tracked.tracked`, from
        the obstacles near each robot: within ``track_radius`` cells at least, :attr:`track_radius` if
        None); both are sound, so their intersection is. Among :attr:`walls`, the walls are occupied and the
        obstacles that the tracks followed into one are carried on (:mod:`aenav.shield.hidden`): where
        they may be is in the bounds with ``hidden``, and in :attr:`hidden_bounds` either way (None where
        there are none), for a caller that avoids them only where it can. Where the :attr:`peer`'s last
        call saw the same grids from the same cells, tracked the same obstacles and looked at least as
        far, its bounds are taken, cut to ``reach``: each is exact within its reach (module doc of
        :mod:`reachable`)."""
        n = self.frames[-1].shape[-1]
        centre = (position / cell_size).floor().long().clamp(0, n - 1).flip(-1)  # (row, column); a robot off
        cells = torch.arange(n, device=centre.device)  # the map (its episode over) is seen from the nearest cell
        near = (cells - centre[:, :1]).abs()[:, :, None].maximum((cells - centre[:, 1:]).abs()[:, None, :])
        tracks = sources = prior = walls = None
        if len(self.frames) > 3:  # where a longer history puts the obstacles near the robot
            least = self.track_radius if track_radius is None else track_radius
            sources = near <= max(tracked_radius(reach, max(steps)), least or 0)
            prior = self._prior(n) if self.carry else None
            walls = self.walls
            if walls is not None:  # no obstacle is tracked in a wall: it stays where it is (module doc)
                sources = sources & ~walls
        levels = (self.levels, self.track_bins, *(getattr(self, name) for name in SWITCHES))
        call = (list(self.frames), centre, tuple(steps), reach, exempt_own_cell, sources, prior, levels)
        peer = self._peers_call(call)
        ghosts = None
        if peer is not None:
            tracks = peer["tracks"]
            if self.carry and tracks is not None:
                self._tracks, self._tracks_at = tracks, self._seen.clone()
                if walls is not None and peer["walls"] is not None and torch.equal(walls, peer["walls"]):
                    ghosts = self._take_hidden(peer["hidden"], peer["emerged"])  # the same tracks into the same walls
            if peer["out"] is not None:
                within = near <= reach
                out = [b & within for b in peer["out"][: len(steps)]]
                apart = None if peer["apart"] is None else [b & within for b in peer["apart"][: len(steps)]]
                self._made = {"call": call, "tracks": tracks, "out": out, "walls": walls, "hidden": ghosts,
                              "emerged": self._emerged_now, "apart": apart}  # fmt: skip
                return self._with_hidden(out, apart, hidden)
        if walls is not None and self.carry and ghosts is None:
            ghosts = self._hidden_now(prior, walls)
        if sources is not None and tracks is None:
            tracker = track
            if self.track_bins is not None:
                out_of_walls = self._emerged_now if walls is not None and self.carry and self.emerge else None
                tracker = partial(track_binned, bins=self.track_bins, emerged=out_of_walls)
            tracks = tracker(self.frames, sources=sources, levels=self.levels, prior=prior,
                             prior_levels=self.prior_levels, tables=self._summed(),
                             walls=walls if self.warm_walls else None)  # fmt: skip
        out = self._reachable_around(centre, steps, cell_size, reach, exempt_own_cell)
        if tracks is not None:
            if self.carry:
                self._tracks, self._tracks_at = tracks, self._seen.clone()
            out = [a & b for a, b in zip(out, tracks.bound(tuple(steps)), strict=True)]
        apart = None
        if walls is not None:
            within = near <= reach
            held = walls & within
            out = [b | held for b in out]
            if ghosts is not None and len(ghosts):
                apart = [h & within for h in ghosts.bound(tuple(steps), len(centre), n)]
        self._made = {"call": call, "tracks": tracks, "out": out, "walls": walls, "hidden": ghosts,
                      "emerged": self._emerged_now, "apart": apart}  # fmt: skip
        return self._with_hidden(out, apart, hidden)

    def _with_hidden(self, out: list[torch.Tensor], apart: list[torch.Tensor] | None, hidden: bool
                     ) -> list[torch.Tensor]:  # fmt: skip
        """:meth:`bounds_around`'s bounds ``out``, the hidden obstacles' ``apart`` OR-ed in with ``hidden``."""
        self.hidden_bounds = apart
        return out if apart is None or not hidden else [b | h for b, h in zip(out, apart, strict=True)]

    def _hidden_now(self, prior: Tracks | None, walls: torch.Tensor) -> Hidden | None:
        """The obstacles tracked into :attr:`walls` at the newest grid, made once per grid: those of the grid
        before (for the robots that have seen just one grid since), moved on, and those that ``prior`` followed
        into a wall."""
        if self._hidden_for is self.frames[-1]:
            return self._hidden
        old = self._hidden
        if old is not None:
            ok = self._hidden_at == self._seen - 1 if len(self._hidden_at) == len(self._seen) else None
            old = None if ok is None else old if bool(ok.all()) else old.rows(ok, renumber=False)
        return self._take_hidden(*hide(old, prior, self.frames, walls, self._summed(), life=self.hidden_life))

    @property
    def _emerged_now(self) -> Hidden | None:
        """:func:`hide`'s boxes that may have stepped out of the walls at the newest grid (None where the hidden boxes
        were made for an older one)."""
        return self._emerged if self.frames and self._hidden_for is self.frames[-1] else None

    def _take_hidden(self, hidden: Hidden | None, out: Hidden | None = None) -> Hidden | None:
        """Keep ``hidden`` (and ``out``, those of the grid before that may have stepped out) for the newest grid."""
        self._hidden, self._hidden_at, self._hidden_for = hidden, self._seen.clone(), self.frames[-1]
        self._emerged = out
        return hidden

    def _reachable_around(self, centre: torch.Tensor, steps: tuple[int, ...], cell_size: float, reach: int,
                          exempt_own_cell: bool) -> list[torch.Tensor]:  # fmt: skip
        """:meth:`bounds_around`'s bound from the last three grids alone."""
        n = self.frames[-1].shape[-1]
        size = 2 * (reach + 2 + max(steps)) + 1  # plus the two steps of history and those of prediction
        middle = (centre.flip(-1) + 0.5) * cell_size
        recent = self.frames[-3:]
        frames = torch.stack(recent)  # one window per frame, at once
        windows = window_around(frames, middle.expand(len(recent), -1, -1), size, cell_size, outside=0.0)
        bounds = torch.cat(reachable(list(windows), tuple(steps), origin=centre - size // 2, grid_size=n))
        if exempt_own_cell:
            bounds[: len(centre), size // 2, size // 2] = False
        return list(paste_around(bounds, centre.repeat(len(steps), 1), reach, n).split(len(centre)))

    def _peers_call(self, call: tuple) -> dict | None:
        """What the :attr:`peer`'s last :meth:`bounds_around` made that this ``call`` may take (the same
        inputs give the same results), or None: ``tracks`` where it tracked the same obstacles in the
        same grids from the same prior, and ``out`` (else None) where it also saw them from the same
        cells, with the same first bound's exemption, for the same first steps and at least as far."""
        made = self.peer._made if self.peer is not None else None
        if made is None:
            return None
        frames, centre, steps, reach, exempt, sources, prior, levels = call
        their_frames, their_centre, their_steps, their_reach, their_exempt, their_sources, their_prior, their_levels = (
            made["call"]
        )
        same = levels == their_levels and len(frames) == len(their_frames)
        same = same and all(a.shape == b.shape and torch.equal(a, b) for a, b in zip(frames, their_frames, strict=True))
        if not same:
            return None
        tracks = None
        if sources is not None and their_sources is not None:
            same_prior = prior is their_prior if prior is None or their_prior is None else prior.same_as(their_prior)
            if torch.equal(sources, their_sources) and same_prior:
                tracks = made["tracks"]
        if (sources is None) != (their_sources is None) or (sources is not None and tracks is None):
            return {"tracks": tracks, "out": None, "walls": made["walls"], "hidden": made["hidden"],
                    "emerged": made["emerged"], "apart": None}  # fmt: skip
        takes = (centre.shape == their_centre.shape and torch.equal(centre, their_centre) and exempt == their_exempt
                 and steps == their_steps[: len(steps)] and reach <= their_reach)  # fmt: skip
        out = made["out"] if takes else None
        apart = made["apart"] if takes else None
        return {"tracks": tracks, "out": out, "walls": made["walls"], "hidden": made["hidden"],
                "emerged": made["emerged"], "apart": apart}  # fmt: skip

    def _summed(self) -> list[torch.Tensor]:
        """The summed tables of the frames but the newest, each made once while it stays remembered (a
        frame that keep or restart replaces is a new tensor, so it gets a table of its own)."""
        old = self._tables
        self._tables = {id(f): old.get(id(f)) or (f, summed(f)) for f in self.frames[:-1]}
        return [self._tables[id(f)][1] for f in self.frames[:-1]]

    def _prior(self, n: int) -> Tracks | None:
        """The tracks made on the grid before the newest, for the robots that have seen just one grid
        since (a restart, or a partial update that left them out, breaks the chain)."""
        tracks = self._tracks
        if tracks is None or tracks.batch != len(self._seen) or tracks.n != n:
            return None
        ok = self._tracks_at == self._seen - 1
        return tracks if ok.all() else tracks.rows(ok, renumber=False)


def _no_free(seen: torch.Tensor) -> torch.Tensor:
    """A :attr:`GridHistory._wall_free` for the robots of ``seen``, none of them found free of walls yet."""
    return torch.zeros(len(seen), 2, dtype=torch.bool, device=seen.device)


def reach_in_cells(steps: int, step_size: float, cell_size: float) -> int:
    """Cells from its own that a robot's ``steps`` steps can touch."""
    return math.ceil(steps * step_size / cell_size) + 1


def tracked_radius(reach: int, steps: int) -> int:
    """Cells around a robot whose obstacles :meth:`GridHistory.bounds_around` tracks for bounds ``steps``
    steps ahead within ``reach`` cells: those that can be within reach by then, and one more."""
    return reach + steps + 1
