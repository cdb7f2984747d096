"""``SafetyShield``: a heading filter around any policy of the Policy API (``HeadingFilter``:
the filter alone, which ``env.shield=true`` applies to every training step).

A learned policy's few failures on static maps are mostly steps into an obstacle cell it
can see. The shield asks the task's own rule (:meth:`NavTask.move_robot`: out of map,
exact segment-versus-cell collision) whether the policy's step is safe, and if not turns to
the nearest heading that is (candidates alternate left and right of the policy's heading).

Static maps never change, so they are checked as they are. Where a robot's grid has changed,
obstacles move, and the grid it sees is the one before they move (TASK.md's step order). The
shield then checks the step against every cell an obstacle can reach by the time the robot
moves (:func:`~aenav.shield.reachable.reachable`, from the last three grids), and with
``lookahead`` also asks that from the step's end some next step avoids where obstacles can
be one step later: a robot that ends a step where an obstacle can move in next cannot avoid
it. The robot's own cell is exempt (it is where the robot already is). Where no heading
passes, the shield relaxes: without the lookahead, then the plain grid, then the policy's
own heading.

:class:`SafetyShield` remembers eight grids and narrows that bound with the motion hypotheses
they allow (:mod:`aenav.shield.tracked`), kept per velocity bin (:mod:`aenav.shield.binned`;
``track_bins=None``: one hull per source) and carried from grid to grid, for the obstacles a
three-step search tracks (the predictive planner's): so it passes the steps that the tracked
planner proved safe by the same tracks, where three grids alone would turn them
(``sota_runs/navigation/levers/track_radius``). Around a planner that tracks them itself (``predictive_tracked``,
``forecast``) it takes the planner's tracks and bounds of the grid at hand, so they are made once per
decision (:attr:`GridHistory.peer`: only where their inputs are the same, so the steps are those of its own).
Among walls (:mod:`aenav.shield.walls`) it first also keeps clear of where the obstacles tracked
into a wall can step out (:mod:`aenav.shield.hidden`; ``hidden=false``: not), relaxing that before
the rest. ``SafetyShield(policy, depth=3)`` is the
three-grid shield; :class:`HeadingFilter`, which training applies, keeps three grids (cheaper).

    policy = SafetyShield(aenav.Policy.load("agent.pt"))
    heading = policy.act(grid, position, target)
"""

from __future__ import annotations

import math

import torch

from aenav.evaluation.rollout import HeadingPolicy, act_with_state, is_privileged
from aenav.shield.binned import BINS
from aenav.shield.history import GridHistory, reach_in_cells, tracked_radius
from aenav.shield.walls import WALL_AFTER
from aenav.task import NavConfig, NavState, NavTask
from aenav.task.config import check_bool, check_int
from aenav.task.core import rules_for

_CHUNK = 1 << 18  # candidate segments tested at once (bounds the lookahead's memory)
TRACK_STEPS = 3  # SafetyShield's tracked obstacles: those of the predictive planner's search (its HORIZON)


class HeadingFilter:
    """The shield's check without a policy: :meth:`filter` turns unsafe headings to the nearest
    safe one (``candidates`` of them spread evenly over the circle); ``lookahead`` adds the
    one-step-later check on moving maps. After each call, ``level[b]`` says which check passed
    robot b's heading (0 = the strictest; the number of checks = none, the heading was kept).
    What :class:`SafetyShield` puts around a policy, and what an env applies during training
    (:class:`aenav.envs.shielded.ShieldedNavEnv`)."""

    def __init__(self, *, candidates: int = 36, lookahead: bool = True, map_size: float = NavConfig.map_size,
                 step_size: float = NavConfig.step_size, depth: int = 3, carry: bool = False,
                 track_radius: int | None = None, track_steps: int | None = None,
                 track_bins: int | None = None, walls: int | None = None, hidden: bool = True) -> None:  # fmt: skip
        if isinstance(candidates, bool) or not isinstance(candidates, int) or candidates < 2:
            raise ValueError(f"candidates must be an integer ≥ 2, got {candidates!r}")
        check_bool("lookahead", lookahead)
        check_bool("hidden", hidden)
        self.hidden = hidden
        """Among walls, keep clear of where the obstacles tracked into them may step out (:mod:`aenav.shield.hidden`)
        wherever some heading can: the strictest checks, relaxed before the others."""
        self.lookahead, self.map_size, self.step_size = lookahead, map_size, step_size
        k = torch.arange(1, candidates)
        # 0, +δ, −δ, +2δ, −2δ, …: the first safe one is the smallest turn.
        self.offsets = torch.cat([torch.zeros(1), ((k + 1) // 2) * torch.where(k % 2 == 1, 1.0, -1.0)])
        self.offsets = self.offsets * (2 * math.pi / candidates)
        if track_steps is not None:
            check_int("track_steps", track_steps, minimum=1)
        self.history = GridHistory(depth=depth, carry=carry, track_radius=track_radius, track_bins=track_bins,
                                   walls=walls)  # fmt: skip
        """``depth`` grids remembered: beyond three, the bound also tests motion hypotheses against
        the older ones (:mod:`aenav.shield.tracked`), carried from grid to grid with ``carry``, for the
        obstacles within ``track_radius`` cells (:class:`GridHistory`), and at least for those that a
        search of ``track_steps`` steps tracks on the grid at hand; kept per velocity bin with
        ``track_bins`` (:mod:`aenav.shield.binned`); the cells still for ``walls`` grids in a wall's shape
        taken for walls (:mod:`aenav.shield.walls`; None: never)."""
        self.track_steps = track_steps
        self.checks: list[str] = []
        """The checks of the last :meth:`filter`, strictest first (``level`` indexes them): also clear of the
        hidden obstacles (:mod:`aenav.shield.hidden`), with the lookahead, the bound alone, the plain grid."""

    def reset(self, batch_size: int | None = None) -> None:
        """New episodes: forget the previous grids."""
        self.history.reset()

    def _task(self, grid_size: int) -> NavTask:
        return rules_for(grid_size, self.map_size, self.step_size)

    @torch.no_grad()
    def filter(self, heading: torch.Tensor, grid: torch.Tensor, position: torch.Tensor) -> torch.Tensor:
        """Safe headings ``[B]`` for the robots at ``position`` on ``grid``, the grid they see now
        (it also enters the history of grids)."""
        grid, position = grid.float().to(heading.device), position.float().to(heading.device)
        task = self._task(grid.shape[-1])
        moving = self.history.update(grid)
        levels: list[tuple[torch.Tensor, torch.Tensor | None]] = []
        self.checks = []
        if moving.any():
            near, later = self._bounds(task, position)
            hidden = self.history.hidden_bounds if self.hidden else None

            def seen(bound: torch.Tensor) -> torch.Tensor:
                return torch.where(moving[:, None, None], bound, grid > 0.5).float()

            if hidden is not None:  # first also clear of the hidden obstacles, now, then now alone
                clear = seen(near | hidden[0])
                stricter = [(clear, seen(later | hidden[1])), (clear, seen(later))]
                levels += stricter if self.lookahead else [(clear, None)]
                self.checks += ["hidden, lookahead", "hidden now, lookahead"] if self.lookahead else ["hidden"]
            near = seen(near)
            if self.lookahead:
                levels.append((near, seen(later)))
                self.checks.append("lookahead")
            levels.append((near, None))
            self.checks.append("bound")
        levels.append((grid, None))
        self.checks.append("grid")
        heading = heading.clone()
        pending = torch.arange(heading.numel(), device=heading.device)
        # Which check passed each robot's heading (len(levels): none did), for diagnostics.
        self.level = torch.full_like(pending, len(levels))
        for level, (view, then) in enumerate(levels):  # the strictest check first, the plain grid last
            if pending.numel() == 0:
                break
            own = self._safe(task, view, then, position, pending, heading[pending])
            self.level[pending[own]] = level
            rows = pending[~own]
            if rows.numel() == 0:  # every pending step passes this check
                break
            k = self.offsets.numel()
            candidates = heading[rows, None] + self.offsets.to(heading.device)[None]  # [R, K]
            ok = self._safe(task, view, then, position, rows.repeat_interleave(k), candidates.reshape(-1))
            ok = ok.view(-1, k)
            found = ok.any(1)
            heading[rows[found]] = candidates[found, ok[found].float().argmax(1)]
            self.level[rows[found]] = level
            pending = rows[~found]  # nothing passes: the next, looser check decides
        return heading

    def _bounds(self, task: NavTask, position: torch.Tensor) -> list[torch.Tensor]:
        """Where obstacles can be when the robot moves, and one step later, around each robot."""
        cell = task.config.cell_size
        reach = reach_in_cells(2, self.step_size, cell)  # cells that two steps can touch
        radius = None  # the history's own
        if self.track_steps is not None:  # the planner's tracks: its proved-safe steps pass (module doc)
            searched = tracked_radius(reach_in_cells(self.track_steps, self.step_size, cell), self.track_steps)
            radius = max(self.history.track_radius or 0, searched)
        return self.history.bounds_around(position, (1, 2), cell_size=cell, reach=reach, track_radius=radius,
                                          hidden=False)  # fmt: skip

    def _safe(self, task: NavTask, view: torch.Tensor, then: torch.Tensor | None,
              position: torch.Tensor, rows: torch.Tensor, heading: torch.Tensor) -> torch.Tensor:  # fmt: skip
        """Whether robot ``rows[s]`` may take ``heading[s]``: the step avoids ``view`` and stays
        on the map, and (with ``then``) some next step from its end avoids ``then``."""
        end, out, collision = task.move_robot(position[rows], heading, view, grid_index=rows)
        ok = ~out & ~collision
        if then is None or not ok.any():
            return ok
        which = ok.nonzero().squeeze(1)
        k = self.offsets.numel()
        angles = self.offsets.to(heading.device)  # any direction will do for the next step
        escape = torch.zeros(which.numel(), dtype=torch.bool, device=heading.device)
        for part in torch.arange(which.numel(), device=heading.device).split(max(1, _CHUNK // k)):
            s = which[part]
            _, out2, hit2 = task.move_robot(
                end[s].repeat_interleave(k, 0), angles.repeat(s.numel()), then, grid_index=rows[s].repeat_interleave(k)
            )
            escape[part] = (~out2 & ~hit2).view(-1, k).any(1)
        ok[which] = escape
        return ok


class SafetyShield(HeadingFilter):
    """``policy`` behind a :class:`HeadingFilter`: its unsafe steps turned to the nearest safe heading
    (by default with the tracked, binned bound of the module doc: ``levers/shield_bins/``)."""

    def __init__(self, policy: HeadingPolicy, *, candidates: int = 36, lookahead: bool = True, depth: int = 8,
                 carry: bool = True, track_radius: int | None = None,
                 track_steps: int | None = TRACK_STEPS, track_bins: int | None = BINS,
                 walls: int | None = WALL_AFTER, hidden: bool = True) -> None:  # fmt: skip
        super().__init__(candidates=candidates, lookahead=lookahead, depth=depth, carry=carry,
                         track_radius=track_radius, track_steps=track_steps, track_bins=track_bins, walls=walls,
                         hidden=hidden,
                         map_size=getattr(policy, "map_size", NavConfig.map_size),
                         step_size=getattr(policy, "step_size", NavConfig.step_size))  # fmt: skip
        self.policy = policy
        if isinstance(getattr(policy, "history", None), GridHistory):  # a tracked planner's tracks, made once
            self.history.peer = policy.history
        if hasattr(policy, "grid_size"):  # a trained Policy's grid, for callers that ask (evaluation)
            self.grid_size = policy.grid_size

    def reset(self, batch_size: int | None = None) -> None:
        """New episodes: forget the previous grids (and reset the wrapped policy)."""
        self.policy.reset(batch_size)
        super().reset(batch_size)

    @property
    def keep(self):
        """``keep(mask)`` where the wrapped policy has one (both then follow only running robots), else None."""
        inner = getattr(self.policy, "keep", None)
        if not callable(inner):
            return None

        def keep(mask: torch.Tensor) -> None:
            self.history.keep(mask)
            inner(mask)

        return keep

    @property
    def privileged(self) -> bool:
        """A shield around a privileged planner (the oracle) is privileged too: it hands on the state."""
        return is_privileged(self.policy)

    @torch.inference_mode()
    def act(self, grid: torch.Tensor, position: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        self.history.restart_new_targets(target.float())  # a robot given a new target starts afresh
        return self.filter(self.policy.act(grid, position, target), grid, position)

    @torch.inference_mode()
    def act_privileged(self, state: NavState, config: NavConfig) -> torch.Tensor:
        """The privileged planner's heading, filtered as any other (the shield itself sees only the grid)."""
        self.history.restart_new_targets(state.target.float())
        return self.filter(act_with_state(self.policy, state, config), state.grid, state.position)
