"""``predictive``: the classical planner for moving obstacles that uses no privileged information.

It sees what every policy sees (grid, position, target) and estimates each obstacle's motion
from the last three grids: the bound of :mod:`aenav.shield.reachable` (the sign of each
obstacle's velocity from its change of cell, a speed under half a cell per step where it stayed,
reflections off the border) gives, ``k`` steps ahead, every cell an obstacle can occupy. It then
plans in space-time against that predicted occupancy: a heading tree search
(:mod:`aenav.planners.search`) ``horizon`` steps deep, step ``k`` checked against the bound ``k``
steps ahead, replanned every step. Where no branch survives the whole horizon, the one that
survives longest wins. A grid counts as moving until it is seen to stay (the shield's rule,
:class:`~aenav.shield.history.GridHistory`); on a grid that stays, the bound is the grid itself
and the cost-to-go is the octile distance field (replanning A*'s), else the straight-line distance,
or, where the tracked planners take cells for walls (:mod:`aenav.shield.walls`), the distance field
over those walls alone: the moving obstacles are the search's, the walls the field's.
"""

from __future__ import annotations

import torch

from aenav.planners.astar import FieldCache
from aenav.planners.search import check_search, euclidean_cost, per_row_cost, search_headings
from aenav.shield.binned import BINS
from aenav.shield.history import GridHistory, reach_in_cells
from aenav.shield.reachable import velocity_signs
from aenav.shield.walls import WALL_AFTER
from aenav.task import NavTask
from aenav.task.config import check_bool, check_real
from aenav.task.core import rules_for
from aenav.task.window import sum_around, window_around, window_sums

HORIZON = 3
"""Steps of the space-time search (and of the bounds that ``obs.bounds`` shows)."""


def window_side(step_size: float, cell_size: float, horizon: int = HORIZON) -> int:
    """S: the side of the square of cells around a robot that ``horizon`` planned steps can touch."""
    return 2 * reach_in_cells(horizon, step_size, cell_size) + 1


class PredictivePlanner:
    """Policy-API planner: ``act(grid, position, target) -> heading``, remembering the last grids."""

    name = "predictive"

    def __init__(self, horizon: int = HORIZON, branching: int = 8, beam: int = 16, settle: int = 5,
                 map_size: float = 4.0, step_size: float = 0.1, risk: float = 0.0,
                 depth: int = 3, carry: bool = False, track_radius: int | None = None,
                 track_bins: int | None = None, boxed_scale: float = 1.0,
                 static_horizon: int | None = None, walls: int | None = None, hidden: bool = True) -> None:  # fmt: skip
        check_search(horizon=horizon, branching=branching, beam=beam)
        check_bool("hidden", hidden)
        self.hidden = hidden
        """Among walls, the search also avoids where the obstacles tracked into them may step out
        (:mod:`aenav.shield.hidden`)."""
        check_real("risk", risk, positive=False)
        check_real("boxed_scale", boxed_scale, positive=True)
        if static_horizon is not None:
            check_search(static_horizon=static_horizon)
            if static_horizon > horizon:
                raise ValueError(f"static_horizon ({static_horizon}) must not exceed horizon ({horizon})")
        self.horizon, self.branching, self.beam = horizon, branching, beam
        self.static_horizon = horizon if static_horizon is None else static_horizon
        """Steps of the search for robots whose grid has settled (None: ``horizon``). There the distance
        field already routes around every wall, so a step or two down it may be enough
        (``levers/static_horizon/``); the robots whose obstacles move keep the whole space-time search."""
        self.risk = float(risk)
        """Weight (metres) of a node's risk in the search's ranking on moving maps: the share of the
        3×3 cells around it where an obstacle can be one step later (0: none, the committed planner)."""
        self.boxed_scale = float(boxed_scale)
        """Where no branch survives the whole horizon against the bound, the search is run again with the
        risk term (``risk`` times the bound's share, :meth:`_risk`; a subclass's other terms unscaled) times
        this, and its heading taken where it survives as deep: among steps it cannot prove safe, the planner
        then weighs how much room to dodge each leaves more than how near the target it ends (1: no second
        search; ``levers/boxed/``)."""
        self.map_size, self.step_size = map_size, step_size
        self.history = GridHistory(settle, depth, carry=carry, track_radius=track_radius, track_bins=track_bins,
                                   walls=walls)  # fmt: skip
        """``depth`` grids remembered (3: the committed planner; more also tests motion hypotheses against
        the older ones, :mod:`aenav.shield.tracked`, carried from grid to grid with ``carry``, for the
        obstacles within ``track_radius`` cells, kept per velocity bin with ``track_bins``:
        :mod:`aenav.shield.binned`; the cells still for ``walls`` grids in a wall's shape taken for walls,
        :mod:`aenav.shield.walls`, None: never)."""
        self._fields = FieldCache(moves=True)
        self._wall_fields = FieldCache(moves=True)  # over the walls alone, for the robots whose obstacles move
        self.searched: list[torch.Tensor] = []
        """What the last plan searched against, step ``k`` of the horizon each ``[R, N, N]`` (float 0/1,
        for the robots it planned for): the bound ``k`` steps ahead near each robot, the grid where it stays."""

    def reset(self, batch_size: int | None = None) -> None:
        self.history.reset()
        self._fields.clear()
        self._wall_fields.clear()

    def keep(self, mask: torch.Tensor) -> None:
        """Follow only the robots of ``mask`` (see :func:`~aenav.evaluation.rollout.rollout`)."""
        self.history.keep(mask)
        self._fields.keep(mask)
        self._wall_fields.keep(mask)

    def restart(self, rows: torch.Tensor) -> None:
        """New episodes for the robots ``rows`` (indices) while the others go on."""
        self.history.restart(rows)

    @torch.inference_mode()
    def act(self, grid: torch.Tensor, position: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        grid, position, target = grid.float(), position.float(), target.float()
        self.history.restart_new_targets(target)  # a robot given a new target starts afresh, as aenav.Policy's do
        moving = self.history.update(grid)
        return self._plan(self.history, moving, grid, position, target, self._field(self._fields, grid, target, moving))

    @torch.inference_mode()
    def act_rows(self, grid: torch.Tensor, position: torch.Tensor, target: torch.Tensor,
                 rows: torch.Tensor) -> torch.Tensor:  # fmt: skip
        """Headings ``[R]`` for the robots ``rows`` alone, which see ``grid[rows]`` (the others'
        memory stays as it is: an env's partial reset). What :meth:`act` would give them."""
        moving = self.history.update(grid.float(), rows)
        grid, position, target = grid[rows].float(), position[rows].float(), target[rows].float()
        # robots whose grid has settled: their fields, outside the batch's cache
        field = self._field(FieldCache(moves=True), grid, target, moving)
        return self._plan(self.history.subset(rows), moving, grid, position, target, field)

    def _field(self, cache: FieldCache, grid: torch.Tensor, target: torch.Tensor, moving: torch.Tensor):
        """The distance field's cost-to-go (:meth:`FieldCache.cost`, from ``cache``, brought up to date for the
        robots whose grid has settled), or None where every robot's grid moves."""
        if moving.all():
            return None
        return cache.cost(grid, target, self._task(grid.shape[-1]).config.cell_size, wanted=~moving)

    def _wall_field(self, history: GridHistory, target: torch.Tensor, moving: torch.Tensor):
        """The robots whose obstacles move among walls (``[B]`` bool) and the distance field's cost-to-go
        over what has stood still there (:attr:`GridHistory.still`: the walls, and the pieces too short to be
        taken for one), or None where no robot's obstacles do."""
        still = history.still
        if still is None:
            return None
        walled = moving & still.flatten(1).any(1)
        if not bool(walled.any()):
            return None
        cache = self._wall_fields if history is self.history else FieldCache(moves=True)  # act_rows: its own
        return walled, cache.cost(still.float(), target, self._task(still.shape[-1]).config.cell_size, wanted=walled)

    def _plan(self, history: GridHistory, moving: torch.Tensor, grid: torch.Tensor, position: torch.Tensor,
              target: torch.Tensor, field) -> torch.Tensor:  # fmt: skip
        """Headings ``[B]``; ``field``: :meth:`_field`'s cost-to-go for the robots whose grid has settled."""
        task = self._task(grid.shape[-1])
        cell = task.config.cell_size
        steps = tuple(range(1, self.horizon + 1))
        any_moving = bool(moving.any())
        if any_moving:
            reach = reach_in_cells(self.horizon, self.step_size, cell)
            bounds = history.bounds_around(position, steps, cell_size=cell, reach=reach, hidden=self.hidden)
            blocked = [torch.where(moving[:, None, None], b, grid > 0.5).float() for b in bounds]
        else:
            blocked = [grid] * self.horizon
        self.searched = blocked
        cost = self._cost_to_go(target, moving, field, any_moving, self._wall_field(history, target, moving))
        penalty = self._risk(history, blocked, moving, cell) if any_moving else None
        if self.static_horizon < self.horizon and any_moving and not moving.all():
            heading, survived = self._search_settled_apart(task, position, target, blocked, grid, cost, penalty, moving)
        else:  # one search for all (every grid settled: as deep as static_horizon)
            depth = self.horizon if any_moving else self.static_horizon
            heading, survived = search_headings(task, position, target, blocked[:depth], cost,
                                                branching=self.branching, beam=self.beam, penalty=penalty)  # fmt: skip
        if any_moving:
            self._rerank_boxed(task, history, position, target, blocked, cost, heading, survived, moving)
            self._boxed_in(task, position, target, blocked, cost, penalty, heading, survived, moving)
        stuck = (survived == 0).nonzero().squeeze(1)
        if stuck.numel():  # no first step avoids the bound: plan on the grid as it is (the shield's last resort)
            heading[stuck] = self._search_rows(task, position, target, stuck, [grid[stuck]] * self.horizon, cost)[0]
        return heading

    def _rerank_boxed(self, task: NavTask, history: GridHistory, position: torch.Tensor, target: torch.Tensor,
                      blocked: list[torch.Tensor], cost, heading: torch.Tensor, survived: torch.Tensor,
                      moving: torch.Tensor) -> None:  # fmt: skip
        """:attr:`boxed_scale`'s second search, in place in ``heading``, for the robots the bound boxes in."""
        if self.boxed_scale == 1 or self.risk == 0:
            return
        rows = boxed_rows(moving, survived, len(blocked))
        if rows.numel() == 0:
            return
        penalty = self._risk(history, blocked, moving, task.config.cell_size, scale=self.boxed_scale, boxed=True)
        again, deeper = self._search_rows(task, position, target, rows, [b[rows] for b in blocked], cost, penalty)
        kept = deeper >= survived[rows]
        heading[rows[kept]] = again[kept]

    def _search_settled_apart(self, task: NavTask, position: torch.Tensor, target: torch.Tensor,
                              blocked: list[torch.Tensor], grid: torch.Tensor, cost, penalty,
                              moving: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:  # fmt: skip
        """:func:`search_headings`'s headings and depths for the batch, the robots whose grid has settled searched
        :attr:`static_horizon` steps deep on it (no risk term: it reads zero there), the others as ever.
        Each robot's search is its own, so splitting the batch changes no robot's plan but the settled ones'.
        For a batch where some robots' grids move and some have settled (the caller's condition)."""
        heading = position.new_zeros(len(moving))
        survived = torch.zeros(len(moving), dtype=torch.long, device=position.device)
        settled = (~moving).nonzero().squeeze(1)
        heading[settled], survived[settled] = self._search_rows(
            task, position, target, settled, [grid[settled]] * self.static_horizon, cost
        )
        rows = moving.nonzero().squeeze(1)
        heading[rows], survived[rows] = self._search_rows(
            task, position, target, rows, [b[rows] for b in blocked], cost, penalty
        )
        return heading, survived

    def _search_rows(self, task: NavTask, position: torch.Tensor, target: torch.Tensor, rows: torch.Tensor,
                     blocked: list[torch.Tensor], cost, penalty=None) -> tuple[torch.Tensor, torch.Tensor]:  # fmt: skip
        """:func:`search_headings` for the robots ``rows`` alone (``blocked``: theirs), with the batch's cost-to-go
        and ``penalty`` read at their places in the batch."""
        sub = None if penalty is None else (lambda depth, points, index: penalty(depth, points, rows[index]))
        return search_headings(task, position[rows], target[rows], blocked, subset_cost(cost, rows),
                               branching=self.branching, beam=self.beam, penalty=sub)  # fmt: skip

    def _boxed_in(self, task: NavTask, position: torch.Tensor, target: torch.Tensor, blocked: list[torch.Tensor],
                  cost, penalty, heading: torch.Tensor, survived: torch.Tensor,
                  moving: torch.Tensor) -> None:  # fmt: skip
        """A subclass's second opinion, in place in ``heading``, where no branch survives the whole
        horizon against the bound (``survived``); this planner has none."""

    def _risk(self, history: GridHistory, blocked: list[torch.Tensor], moving: torch.Tensor, cell: float,
              scale: float = 1.0, boxed: bool = False):  # fmt: skip
        """The search's :data:`~aenav.planners.search.Penalty` (None without one): ``risk`` times the
        share of the 3×3 cells around a node at depth d that the bound of step d + 2 holds (the last
        one at the horizon), for robots whose grid moves, times ``scale``; beyond the border counts as held.
        ``boxed``: for the second search of the robots the bound boxes in (a subclass's own terms may differ)."""
        if self.risk == 0:
            return None
        walls = history.walls  # they do not move: no risk (a door is as safe as the room)
        if walls is not None:
            blocked = [torch.where(walls, 0.0, b) for b in blocked]

        sums: dict[int, torch.Tensor] = {}  # each bound's 3×3 sums, made once for all the nodes that read it

        def penalty(depth: int, points: torch.Tensor, rows: torch.Tensor) -> torch.Tensor:
            step = min(depth + 1, len(blocked) - 1)
            if step not in sums:
                sums[step] = window_sums(blocked[step], outside=1.0)
            # The 3×3 window's mean, as a sum of 0/1 over 9 (exactly the mean's value). A node more than
            # one cell beyond the border reads the ring's value, but it has left the map: the search drops it.
            near = sum_around(sums[step], points, cell, grid_index=rows) / 9
            out = self.risk * near * moving[rows]
            return out if scale == 1 else scale * out

        return penalty

    def searched_windows(self, position: torch.Tensor) -> torch.Tensor:
        """``[R, horizon, S, S]``: the cells around each robot (``position`` ``[R, 2]``, those of the
        last plan) that :attr:`searched` holds, S = 2·reach + 1, all that a plan's steps can touch;
        beyond the border, occupied (as the task's out-of-map rule)."""
        cell = self._task(self.searched[0].shape[-1]).config.cell_size
        where = position[:, None].expand(-1, self.horizon, 2)
        side = window_side(self.step_size, cell, self.horizon)
        return window_around(torch.stack(self.searched, 1), where, side, cell, outside=1.0)

    def motion(self) -> torch.Tensor:
        """Its motion estimate from the grids seen so far (:func:`~aenav.shield.reachable.velocity_signs`):
        per occupied cell, the sign of the obstacle's velocity along rows and columns (0: unknown)."""
        if len(self.history.frames) < 2:
            raise ValueError("the motion estimate needs at least two grids: call act on two steps first")
        return velocity_signs(self.history.frames)

    def _cost_to_go(self, target: torch.Tensor, moving: torch.Tensor, field, any_moving: bool, walled=None):
        """The distance field (``field``: :meth:`_field`'s) for robots whose grid stays, the straight line for
        the others (one of the two alone where the batch's robots all take it: ``any_moving``, ``moving.any()``),
        or for those among walls the field over the walls (``walled``: :meth:`_wall_field`'s)."""
        straight = euclidean_cost(target)
        if walled is not None:
            straight = per_row_cost(*walled, straight)
        if field is None:
            return straight
        if not any_moving:
            return field
        return per_row_cost(~moving, field, straight)

    def _task(self, grid_size: int) -> NavTask:
        return rules_for(grid_size, self.map_size, self.step_size)


class RiskAwarePlanner(PredictivePlanner):
    """``predictive_risk``: the ``predictive`` planner ranking its search's nodes by risk too, with
    the weight that the lever of ``sota_runs/navigation/levers/predictive_risk/`` chose on
    training-like episodes (never the evaluation suites). A second classical baseline, so that the
    committed ``predictive`` figures, and the frame of ``experiment=predictive_td3``, stay as they were."""

    name = "predictive_risk"

    def __init__(self, risk: float = 0.25, **kwargs) -> None:
        super().__init__(risk=risk, **kwargs)


class TrackedPlanner(RiskAwarePlanner):
    """``predictive_tracked``: the risk-aware planner remembering eight grids, so that its bound also
    tests motion hypotheses against the five older ones (:mod:`aenav.shield.tracked`): a fast obstacle's
    bound a few steps ahead shrinks to a few cells. The hypotheses are carried from grid to grid
    (``carry``), so that they remember what frames beyond the history said, at a fraction of the cost.
    Each source's hypotheses are kept per velocity bin (``track_bins``, :mod:`aenav.shield.binned`;
    None: one hull per source), so that the carried frames narrow a fast obstacle's diagonal in (place,
    velocity), not its hull. The depth, the carry and the bins are the levers of
    ``sota_runs/navigation/levers/tracked_history/``, ``tracked_carry/`` and ``tracked_bins/``, chosen on
    training-like episodes."""

    name = "predictive_tracked"

    def __init__(self, depth: int = 8, carry: bool = True, track_bins: int | None = BINS,
                 walls: int | None = WALL_AFTER, **kwargs) -> None:  # fmt: skip
        super().__init__(depth=depth, carry=carry, track_bins=track_bins, walls=walls, **kwargs)


class BoxedPlanner(TrackedPlanner):
    """``predictive_boxed``: the tracked planner that, where the bound boxes a robot in (no branch survives
    the horizon), searches again with its risk term four times as heavy (``boxed_scale=4``), so that among
    steps it cannot prove safe it keeps room to dodge rather than end nearest the target. The scale is
    the lever of ``sota_runs/navigation/levers/boxed/``, chosen on training-like episodes: ahead of the
    tracked planner at 0.5 and 1 m/s, and of ``forecast`` with the same second search at 1 m/s. A
    classical baseline of its own, so that ``predictive_tracked``'s figures, and ``forecast``'s ranking
    built on it, stay as they were."""

    name = "predictive_boxed"

    def __init__(self, boxed_scale: float = 4.0, **kwargs) -> None:
        super().__init__(boxed_scale=boxed_scale, **kwargs)


def boxed_rows(moving: torch.Tensor, survived: torch.Tensor, horizon: int) -> torch.Tensor:
    """The robots (indices) whose obstacles move and whose every branch dies within the horizon, though some
    first step survives: those the bound boxes in."""
    return (moving & (survived > 0) & (survived < horizon)).nonzero().squeeze(1)


def subset_cost(cost, rows: torch.Tensor):
    """A cost-to-go (and its guide) over a subset ``rows`` of the batch, indexed by position in the subset."""

    def sub(points: torch.Tensor, index: torch.Tensor) -> torch.Tensor:
        return cost(points, rows[index])

    if hasattr(cost, "guide"):
        sub.guide = lambda points, index: cost.guide(points, rows[index])  # type: ignore[attr-defined]
    return sub
