"""The navigation task of TASK.md as batched torch code: reset and step.

This is the one place where the rules live. ``NavEnv`` (TorchRL), ``NavGymEnv``
(Gymnasium), evaluation and the planners all call :class:`NavTask`. The task is
functional: :meth:`NavTask.reset` and :meth:`NavTask.step` return a new
:class:`NavState` and never write into the old one, so a tensor handed out as an
observation stays valid after later steps.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass, fields, replace

import torch

from aenav.task.collision import segment_hits_grid, window_size
from aenav.task.config import NavConfig
from aenav.task.generators import draw_walls
from aenav.task.maps import as_grid_batch
from aenav.task.obstacles import (
    cell_centres,
    cells_to_grid,
    move_obstacles,
    rasterise,
    sample_obstacle_cells,
    sample_velocities,
)
from aenav.task.octile import cell_of, reachable_from

_CELL_MARGIN = 1e-3
"""Sampled start/target positions keep this fraction of a cell from its border, so
that rounding never puts them on (or across) the edge of an occupied neighbour."""
_PLACEMENT_CANDIDATES = 16
_PLACEMENT_ROUNDS = 32
_EPISODE_CHUNK = 256
"""Episodes on generated maps drawn at once (:meth:`NavTask._served`)."""


@dataclass(frozen=True)
class NavState:
    """Everything that evolves in a batch of B episodes."""

    grid: torch.Tensor  # [B, N, N] float 0/1, the current occupancy
    position: torch.Tensor  # [B, 2] float32, metres
    target: torch.Tensor  # [B, 2] float32, metres
    steps: torch.Tensor  # [B] int64, steps taken in the episode
    obstacles: torch.Tensor  # [B, K_max, 2] obstacle centres (moving maps; else empty)
    velocities: torch.Tensor  # [B, K_max, 2] obstacle velocities (moving maps; else empty)
    active: torch.Tensor  # [B, K_max] bool, which obstacle slots are real
    walls: torch.Tensor | None = None
    """[B, N, N] float 0/1: the walls under moving obstacles (generated moving maps); else [B, 0, 0]
    (``None`` is taken for that)."""

    def __post_init__(self) -> None:
        if self.walls is None:
            object.__setattr__(self, "walls", torch.zeros(self.position.shape[0], 0, 0, device=self.position.device))

    @property
    def batch_size(self) -> int:
        return self.position.shape[0]

    def rows(self, rows: torch.Tensor) -> NavState:
        """The episodes of ``rows`` (indices or a bool mask), as a state of their own."""
        return NavState(**{f.name: getattr(self, f.name)[rows] for f in fields(self)})

    @staticmethod
    def cat(states: Sequence[NavState]) -> NavState:
        return NavState(**{f.name: torch.cat([getattr(x, f.name) for x in states]) for f in fields(NavState)})

    def index_update(self, rows: torch.Tensor, other: NavState) -> NavState:
        """A new state whose ``rows`` come from ``other`` (``other`` has len(rows) rows)."""
        return NavState(
            **{f.name: getattr(self, f.name).index_copy(0, rows, getattr(other, f.name)) for f in fields(self)}
        )


@dataclass(frozen=True)
class StepResult:
    """What one step reports: exactly one of the four events, or none."""

    reward: torch.Tensor  # [B] float32
    terminated: torch.Tensor  # [B] bool: success | collision | out_of_map
    truncated: torch.Tensor  # [B] bool: max_steps reached without a terminal event
    success: torch.Tensor  # [B] bool
    collision: torch.Tensor  # [B] bool
    out_of_map: torch.Tensor  # [B] bool


class NavTask:
    """Samples episodes and applies TASK.md's step rules to a batch of robots.

    Args:
        config: the task's parameters.
        maps: optional user grids (``[N, N]`` or ``[M, N, N]`` or a sequence of
            ``[N, N]``), used as they are and static; episodes cycle through them.
            Without maps every episode draws a random map.
        device: where every tensor lives.
        seed: seeds the task's own generator (see :meth:`seed`).
    """

    def __init__(
        self,
        config: NavConfig | None = None,
        *,
        maps: torch.Tensor | Sequence | None = None,
        device: torch.device | str = "cpu",
        seed: int | None = None,
    ) -> None:
        self.config = config if config is not None else NavConfig()
        self.device = torch.device(device)
        cfg = self.config
        self.maps = None
        if maps is not None:
            if cfg.moving:
                raise ValueError(
                    "moving=True cannot be combined with user maps: TASK.md uses a given grid as it is, static"
                )
            if cfg.map_kind != "scatter":
                raise ValueError(
                    f"map_kind={cfg.map_kind!r} draws random maps; it cannot be combined with user maps "
                    "(use map_kind=scatter)"
                )
            self.maps = as_grid_batch(maps, cfg.grid_size, name="maps").to(self.device)
        self._next_map = 0
        self._window = window_size(cfg.step_size, cfg.cell_size)
        self.generator = torch.Generator(device=self.device)
        self.seed(seed)

    # ----------------------------------------------------------------- seeding
    def seed(self, seed: int | None) -> None:
        """Reseed the task's generator; ``None`` draws a fresh seed. Also restarts map cycling."""
        if seed is None:
            seed = int(torch.randint(0, 2**62, ()).item())
        self.generator.manual_seed(int(seed))
        self._next_map = 0
        self._chunk: NavState | None = None  # generated maps' episodes drawn and not all served yet
        self._next_episode = 0

    def sampler_state(self) -> dict:
        """Where the episode sampler stands (the generator and, with user maps, the next map; on
        generated maps, the generator as the current chunk began and how much of it was served):
        what a training checkpoint saves so that a resumed run draws the same episodes."""
        if self._chunk is not None:
            return {"generator": self._chunk_generator, "next_map": self._next_map, "chunk_served": self._next_episode}
        return {"generator": self.generator.get_state(), "next_map": self._next_map}

    def load_sampler_state(self, state: dict) -> None:
        self.generator.set_state(state["generator"])
        self._next_map = int(state["next_map"])
        self._chunk, self._next_episode = None, 0
        if "chunk_served" in state:  # draw the chunk again, then skip what was served
            self._chunk_generator = self.generator.get_state()
            self._chunk, self._next_episode = self._draw(_EPISODE_CHUNK), int(state["chunk_served"])

    # ------------------------------------------------------------------- reset
    def reset(self, batch_size: int) -> NavState:
        """Fresh episodes for a whole batch."""
        if batch_size < 1:
            raise ValueError(f"batch_size must be ≥ 1, got {batch_size}")
        if self.maps is None and self.config.map_kind != "scatter":
            return self._served(batch_size)
        return self._draw(batch_size)

    def _served(self, batch_size: int) -> NavState:
        """Episodes on generated maps, served in order from chunks of :data:`_EPISODE_CHUNK` drawn at
        once: drawing walls and checking reachability cost about the same for one map as for
        hundreds. The episodes depend on the seed alone, not on how many each reset asks for."""
        parts, need = [], batch_size
        while need:
            if self._chunk is None or self._next_episode == self._chunk.batch_size:
                self._chunk_generator = self.generator.get_state()
                self._chunk, self._next_episode = self._draw(_EPISODE_CHUNK), 0
            take = min(need, self._chunk.batch_size - self._next_episode)
            parts.append(self._chunk.rows(torch.arange(self._next_episode, self._next_episode + take)))
            self._next_episode += take
            need -= take
        return parts[0] if len(parts) == 1 else NavState.cat(parts)

    def _draw(self, batch_size: int) -> NavState:
        cfg = self.config
        gen, dev = self.generator, self.device
        obstacles = torch.zeros(batch_size, 0, 2, device=dev)  # static maps need only their grid
        velocities, active = obstacles, torch.zeros(batch_size, 0, dtype=torch.bool, device=dev)
        walls = no_walls = torch.zeros(batch_size, 0, 0, device=dev)
        if self.maps is not None:
            index = torch.arange(self._next_map, self._next_map + batch_size, device=dev)
            self._next_map += batch_size
            grid = self.maps[index % self.maps.shape[0]]
        else:
            if cfg.map_kind != "scatter":
                walls = draw_walls(cfg.map_kind, batch_size, cfg.grid_size, generator=gen, device=dev).float()
            cells, slots = sample_obstacle_cells(
                batch_size, cfg.grid_size, cfg.k_min, cfg.k_max, generator=gen, device=dev
            )
            grid = cells_to_grid(cells, slots, cfg.grid_size)
            if walls.numel():
                grid = torch.maximum(grid, walls)
            if cfg.moving:  # obstacles start at their cells' centres
                obstacles, active = cell_centres(cells, cfg.grid_size, cfg.cell_size), slots
                velocities = sample_velocities(active, cfg.v_max, generator=gen)
                if cfg.still_fraction:  # drawn only then: runs without it keep their random stream
                    still = torch.rand(batch_size, generator=gen, device=dev) < cfg.still_fraction
                    velocities = velocities * (~still)[:, None, None]
        occupied = grid.flatten(1) > 0.5
        # Moving maps: no obstacle within one cell (8-neighbourhood) of the start cell.
        clearance = 1 if cfg.moving else 0
        if walls.numel():  # generated maps: a target the start can reach (past walls alone if obstacles move)
            start, target = self._reachable_pair(occupied, walls if cfg.moving else grid, clearance)
        else:
            start = self._sample_positions(occupied, name="start", clearance=clearance)
            target = self._sample_positions(occupied, name="target", away_from=start)
        return NavState(
            grid=grid,
            position=start,
            target=target,
            steps=torch.zeros(batch_size, dtype=torch.long, device=dev),
            obstacles=obstacles,
            velocities=velocities,
            active=active,
            walls=walls if cfg.moving else no_walls,
        )

    def _reachable_pair(
        self, occupied: torch.Tensor, routes: torch.Tensor, clearance: int
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """A start and a target per map that an octile path over the free cells of ``routes``
        ``[B, N, N]`` joins; a start from which no target can be reached is drawn again."""
        cfg = self.config
        start = self._sample_positions(occupied, name="start", clearance=clearance)
        target = torch.empty_like(start)
        pending = torch.arange(occupied.shape[0], device=self.device)
        for _ in range(_PLACEMENT_ROUNDS):
            reachable = reachable_from(routes[pending], cell_of(start[pending], cfg.cell_size, cfg.grid_size))
            found, left = self._sample_positions(
                occupied[pending], name="target", away_from=start[pending], allowed=reachable, partial=True
            )
            done = torch.ones(len(pending), dtype=torch.bool, device=self.device)
            done[left] = False
            target[pending[done]] = found[done]
            pending = pending[~done]
            if pending.numel() == 0:
                return start, target
            start[pending] = self._sample_positions(occupied[pending], name="start", clearance=clearance)
        raise ValueError(
            f"could not place a reachable start and target on {pending.numel()} map(s) of map_kind={cfg.map_kind!r} "
            f"(first: row {int(pending[0])}): the map has too little connected free space"
        )

    def start_at(self, start: torch.Tensor, target: torch.Tensor, grid: torch.Tensor) -> NavState:
        """Episodes on given static grids ``[B, N, N]`` from chosen starts to chosen targets
        ``[B, 2]`` (a user's map with their own start and goal), not sampled."""
        batch = start.shape[0]
        empty = torch.zeros(batch, 0, 2, device=self.device)
        return NavState(
            grid=grid.to(self.device, torch.float32),
            position=start.to(self.device, torch.float32),
            target=target.to(self.device, torch.float32),
            steps=torch.zeros(batch, dtype=torch.long, device=self.device),
            obstacles=empty,
            velocities=empty,
            active=torch.zeros(batch, 0, dtype=torch.bool, device=self.device),
            walls=torch.zeros(batch, 0, 0, device=self.device),
        )

    def reset_rows(self, state: NavState, rows: torch.Tensor) -> NavState:
        """A new state in which the episodes of ``rows`` (bool mask ``[B]`` or indices) restart."""
        if rows.dtype == torch.bool:
            rows = rows.nonzero().squeeze(-1)
        if rows.numel() == 0:
            return state
        return state.index_update(rows, self.reset(rows.numel()))

    def _sample_positions(
        self,
        occupied: torch.Tensor,
        *,
        name: str,
        clearance: int = 0,
        away_from: torch.Tensor | None = None,
        allowed: torch.Tensor | None = None,
        partial: bool = False,
    ) -> torch.Tensor | tuple[torch.Tensor, torch.Tensor]:
        """One position per row, uniform over the free cells' area, by rejection.

        A candidate is kept if its cell and every cell within ``clearance`` cells
        (8-neighbourhood) is free, and, given ``away_from``, if it lies at least
        ``min_start_target_distance`` from it, and, given ``allowed`` ``[B, N²]`` (bool), if its
        cell is allowed; with ``partial``, the rows left unplaced are returned (with the positions)
        instead of raised. Candidates are drawn uniformly over the
        map, then, for maps with little free space, uniformly over free cells; the
        loop runs over rounds of candidates for the unfinished rows, never over rows.
        """
        cfg = self.config
        n_cells = cfg.grid_size**2
        out = torch.empty(occupied.shape[0], 2, device=self.device)
        pending = torch.arange(occupied.shape[0], device=self.device)
        for round_ in range(_PLACEMENT_ROUNDS):
            blocked = occupied[pending]
            if round_ < _PLACEMENT_ROUNDS // 2:
                cells = torch.randint(
                    0,
                    n_cells,
                    (len(pending), _PLACEMENT_CANDIDATES),
                    generator=self.generator,
                    device=self.device,
                )
            else:
                free = ~blocked if allowed is None else ~blocked & allowed[pending]
                if not free.any(1).all():
                    break
                cells = torch.multinomial(
                    free.float(), _PLACEMENT_CANDIDATES, replacement=True, generator=self.generator
                )
            ok = ~_blocked_near(blocked, cells, cfg.grid_size, clearance)
            if allowed is not None:
                ok &= allowed[pending].gather(1, cells)
            candidates = self._position_in_cell(cells)  # [P, C, 2]
            if away_from is not None:
                distance = (candidates - away_from[pending, None]).norm(dim=-1)
                ok &= distance >= cfg.min_start_target_distance
            first = ok.float().argmax(1)
            found = ok.any(1)
            chosen = candidates[torch.arange(len(pending), device=self.device), first]
            out[pending[found]] = chosen[found]
            pending = pending[~found]
            if pending.numel() == 0:
                return (out, pending) if partial else out
        if partial:
            return out, pending
        rule = f" with {clearance} free cell(s) around it" if clearance else ""
        if away_from is not None:
            rule += f" at least min_start_target_distance={cfg.min_start_target_distance} m from the start"
        raise ValueError(
            f"could not place the {name}{rule} on {pending.numel()} map(s) (first: row "
            f"{int(pending[0])}): the map has too little free space"
        )

    def _position_in_cell(self, cell: torch.Tensor) -> torch.Tensor:
        cfg = self.config
        n = cfg.grid_size
        ij = torch.stack((cell % n, torch.div(cell, n, rounding_mode="floor")), dim=-1)
        u = torch.rand(ij.shape, generator=self.generator, device=self.device)
        u = u * (1 - 2 * _CELL_MARGIN) + _CELL_MARGIN
        return (ij.float() + u) * cfg.cell_size

    # -------------------------------------------------------------------- step
    def step(self, state: NavState, heading: torch.Tensor) -> tuple[NavState, StepResult]:
        """Apply TASK.md's step, in its order, to every robot of the batch."""
        cfg = self.config
        heading = self.check_heading(heading, state.batch_size).to(self.device)
        # 1. Obstacles move and the grid is rebuilt.
        if cfg.moving:
            obstacles, velocities = move_obstacles(state.obstacles, state.velocities, cfg.dt, cfg.map_size)
            grid = self.occupancy(obstacles, state.active, state.walls)
        else:
            obstacles, velocities, grid = state.obstacles, state.velocities, state.grid
        # 2.–4. The robot moves; out of map; collision with the current grid.
        position, out, collision = self.move_robot(state.position, heading, grid)
        # 5. Goal.
        distance = (position - state.target).norm(dim=-1)
        success = (distance <= cfg.goal_radius) & ~out & ~collision
        # 6. Reward.
        reward = torch.where(
            out,
            cfg.reward_out_of_map,
            torch.where(collision, cfg.reward_collision, torch.where(success, cfg.reward_goal, -distance)),
        )
        terminated = out | collision | success
        # 7. Truncation.
        steps = state.steps + 1
        truncated = (steps >= cfg.max_steps) & ~terminated
        new_state = replace(
            state, grid=grid, position=position, steps=steps, obstacles=obstacles, velocities=velocities
        )
        return new_state, StepResult(
            reward=reward,
            terminated=terminated,
            truncated=truncated,
            success=success,
            collision=collision,
            out_of_map=out,
        )

    def occupancy(self, obstacles: torch.Tensor, active: torch.Tensor, walls: torch.Tensor) -> torch.Tensor:
        """The grid ``[B, N, N]`` of moving obstacles at ``obstacles`` over the map's ``walls``
        (``[B, 0, 0]``: none): step rule 1's rebuilt grid, and a privileged planner's future one."""
        cfg = self.config
        grid = rasterise(obstacles, active, cfg.grid_size, cfg.cell_size)
        return torch.maximum(grid, walls) if walls.numel() else grid

    def move_robot(
        self,
        position: torch.Tensor,
        heading: torch.Tensor,
        grid: torch.Tensor,
        grid_index: torch.Tensor | None = None,
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Step rules 2–4 for headings ``[B]`` from ``position`` on ``grid``: the new position,
        out of map, and collision (a segment that meets an occupied cell, inside the map).
        :meth:`step` applies it; a safety filter can ask it about candidate headings, each
        against ``grid[grid_index[b]]`` where ``grid_index`` is given."""
        cfg = self.config
        heading = wrap_angle(heading.to(position.dtype))
        end = position + torch.stack((heading.cos(), heading.sin()), dim=-1) * cfg.step_size
        out = ((end < 0) | (end > cfg.map_size)).any(-1)
        hits = segment_hits_grid(
            position, end, grid, cfg.cell_size, self._window, cfg.contact_tolerance, grid_index=grid_index
        )
        return end, out, hits & ~out

    @staticmethod
    def check_heading(heading: torch.Tensor, batch_size: int) -> torch.Tensor:
        """Headings ``[B]`` (or ``[B, 1]``); non-finite values raise instead of being clamped."""
        heading = torch.as_tensor(heading)
        if heading.dim() == 2 and heading.shape[-1] == 1:
            heading = heading.squeeze(-1)
        if heading.shape != (batch_size,):
            raise ValueError(
                f"action must hold one heading per robot, shape ({batch_size},) or "
                f"({batch_size}, 1); got shape {tuple(heading.shape)}"
            )
        if not heading.is_floating_point():
            heading = heading.float()
        if not torch.isfinite(heading).all():
            bad = heading[~torch.isfinite(heading)]
            raise ValueError(f"action contains non-finite heading(s): {bad.tolist()[:8]}")
        return heading


def _blocked_near(occupied: torch.Tensor, cells: torch.Tensor, grid_size: int, radius: int) -> torch.Tensor:
    """Whether any cell within ``radius`` (Chebyshev) of each of ``cells`` ``[P, C]`` is
    occupied; ``occupied`` is ``[P, N²]`` bool. Cells beyond the border count as free."""
    if radius == 0:
        return occupied.gather(1, cells)
    i = torch.div(cells, grid_size, rounding_mode="floor")
    j = cells % grid_size
    shifts = torch.arange(-radius, radius + 1, device=cells.device)
    ni = (i[..., None, None] + shifts[:, None]).expand(*cells.shape, len(shifts), len(shifts))
    nj = (j[..., None, None] + shifts[None, :]).expand_as(ni)
    inside = (ni >= 0) & (ni < grid_size) & (nj >= 0) & (nj < grid_size)
    flat = (ni.clamp(0, grid_size - 1) * grid_size + nj.clamp(0, grid_size - 1)).flatten(2)
    hit = occupied.gather(1, flat.flatten(1)).view(flat.shape) & inside.flatten(2)
    return hit.any(-1)


@functools.cache
def rules_for(grid_size: int, map_size: float, step_size: float) -> NavTask:
    """The task's step rules (:meth:`NavTask.move_robot`) for a grid of this size, built once: what a
    planner or a filter asks about candidate steps on the grids it is handed."""
    return NavTask(NavConfig(grid_size=grid_size, map_size=map_size, step_size=step_size), device="cpu")


def wrap_angle(angle: torch.Tensor) -> torch.Tensor:
    """Wrap radians into [-π, π)."""
    return torch.remainder(angle + math.pi, 2 * math.pi) - math.pi
