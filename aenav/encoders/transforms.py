"""TensorDict-native observation transforms: grid → features, poses → pose features, and
their concatenation into the agent's ``observation``.

    NavEnv ─► [PreviousGrid] ─► [EgoPatch] ─► GridEncoder ─► [VisitCounts ─► VisitPatch]
           ─► pose features ─► CatTensors("observation")

Pose features are the paper's [x, y, x_t, y_t] in [-1, 1] (``ObservationNorm``) or the
goal relative to the robot (:class:`GoalFeatures`).

Each runs on step and on reset (TorchRL 0.14.1 skips a custom transform's ``_call``
on reset unless ``_reset`` is overridden, so both transforms here override it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import torch
from tensordict import TensorDictBase
from torch import nn
from torchrl.data import Bounded, Categorical, Composite, Unbounded
from torchrl.envs import CatTensors, Compose, ObservationNorm, Transform

from aenav.encoders.config import AE_KINDS
from aenav.task.octile import SUCCESSOR_CELLS, cell_of, distance_field, successors
from aenav.task.route import ROUTE_CLEARANCE, flat_rows, route_heading
from aenav.task.window import egocentric_patch, window_around

POSE_KEYS = ("position", "target")
NORMALISED_POSE_KEYS = ("position_norm", "target_norm")
POSE_DIMS = {"absolute": 4, "relative": 8}
VISIT_CAP = 3.0
"""Visit counts are capped here before they are scaled to [0, 1]."""


class GridEncoder(Transform):
    """``grid`` (``[*B, H, W]``) → ``grid_code`` (``[*B, code]``) through a frozen encoder.

    Recomputed every step (obstacles may move), batched, without gradients. With
    ``encoder=None`` the grid is only flattened, written as ``grid_cells`` (``obs=raw|local``).
    """

    def __init__(
        self,
        encoder: nn.Module | None,
        code_size: int,
        *,
        in_key: str = "grid",
        out_key: str | None = None,
    ) -> None:
        out_key = out_key or ("grid_cells" if encoder is None else "grid_code")
        super().__init__(in_keys=[in_key], out_keys=[out_key])
        self.encoder = (encoder if encoder is not None else nn.Identity()).eval().requires_grad_(False)
        self.code_size = code_size

    def _apply_transform(self, grid: torch.Tensor) -> torch.Tensor:
        with torch.no_grad():
            return self.encoder(grid.flatten(-2))

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        return self._call(tensordict_reset)

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        source = observation_spec[self.in_keys[0]]
        observation_spec[self.out_keys[0]] = Unbounded(
            shape=(*observation_spec.shape, self.code_size), dtype=source.dtype, device=source.device
        )
        return observation_spec

    def train(self, mode: bool = True) -> GridEncoder:
        """The encoder stays in eval mode: its weights are frozen features, not a learner."""
        super().train(mode)
        self.encoder.eval()
        return self


class ObservationTransform(Transform):
    """A transform whose ``_call`` writes observation keys: run on step, on reset (which
    TorchRL 0.14 skips unless ``_reset`` says so), and outside an env (a replay buffer,
    ``aenav.Policy``) the same way."""

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        return self._call(tensordict_reset)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        return self._call(tensordict)


class EgoPatch(ObservationTransform):
    """``grid`` + ``position`` → ``ego_patch`` ``[*B, P, P]``: the cells around the robot,
    cells beyond the border occupied."""

    def __init__(self, patch_size: int, cell_size: float, *, in_key: str = "grid", out_key: str = "ego_patch") -> None:
        super().__init__(in_keys=[in_key, "position"], out_keys=[out_key])
        self.patch_size, self.cell_size = patch_size, cell_size

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        patch = egocentric_patch(
            next_tensordict.get(self.in_keys[0]), next_tensordict.get("position"), self.patch_size, self.cell_size
        )
        next_tensordict.set(self.out_keys[0], patch)
        return next_tensordict

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        grid = observation_spec[self.in_keys[0]]
        observation_spec[self.out_keys[0]] = Bounded(
            0.0, 1.0, shape=(*observation_spec.shape, self.patch_size, self.patch_size),
            dtype=grid.dtype, device=grid.device,
        )  # fmt: skip
        return observation_spec


class PreviousGrid(Transform):
    """``grid_prev``: the grid one step ago (the current one right after a reset).

    Read from the step's input, so the carried tensordict must keep ``grid``; outside an env
    (``aenav.Policy``) the caller puts ``grid_prev`` in, or it defaults to ``grid``."""

    def __init__(self, *, in_key: str = "grid", out_key: str = "grid_prev") -> None:
        super().__init__(in_keys=[in_key], out_keys=[out_key])

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> TensorDictBase:
        previous = tensordict.get(self.in_keys[0], None)
        if previous is None:
            raise KeyError(f"PreviousGrid needs {self.in_keys[0]!r} in the step's input (do not exclude it)")
        next_tensordict.set(self.out_keys[0], previous.clone())
        return next_tensordict

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        tensordict_reset.set(self.out_keys[0], tensordict_reset.get(self.in_keys[0]).clone())
        return tensordict_reset

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        if self.out_keys[0] not in tensordict:
            tensordict.set(self.out_keys[0], tensordict.get(self.in_keys[0]))
        return tensordict

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        observation_spec[self.out_keys[0]] = observation_spec[self.in_keys[0]].clone()
        return observation_spec


class GoalFeatures(ObservationTransform):
    """``goal_features`` ``[*B, 8]``: the goal vector and distance over L, the distance in
    cells capped at ``near`` (over ``near``: the resolution the last steps need, which
    distance / L squeezes to a few hundredths), the unit direction to the goal, and the
    robot's offset from its cell's centre in cells (which says how a step will move it
    against the patch's cells)."""

    def __init__(
        self, map_size: float, cell_size: float, *, near: float = 10.0, out_key: str = "goal_features"
    ) -> None:
        super().__init__(in_keys=list(POSE_KEYS), out_keys=[out_key])
        self.map_size, self.cell_size, self.near = map_size, cell_size, near

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        position, target = next_tensordict.get("position"), next_tensordict.get("target")
        delta = target - position
        distance = delta.norm(dim=-1, keepdim=True)
        direction = delta / distance.clamp_min(1e-6)
        cells = position / self.cell_size
        offset = cells - torch.floor(cells) - 0.5
        close = (distance / self.cell_size).clamp(max=self.near) / self.near
        features = torch.cat((delta / self.map_size, distance / self.map_size, close, direction, offset), -1)
        next_tensordict.set(self.out_keys[0], features)
        return next_tensordict

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        position = observation_spec["position"]
        observation_spec[self.out_keys[0]] = Unbounded(
            shape=(*observation_spec.shape, POSE_DIMS["relative"]), dtype=position.dtype, device=position.device
        )
        return observation_spec


class VisitCounts(Transform):
    """``visits`` ``[*B, N, N]``: how often the robot has been in each cell this episode
    (the start cell counts once). A memory for a memoryless actor: a deterministic policy
    that sees where it has already been can leave a loop it would otherwise repeat forever.

    Carried from step to step in the tensordict (the collector keeps it); outside an env
    (``aenav.Policy``) the caller keeps the counts."""

    def __init__(self, grid_size: int, cell_size: float, *, out_key: str = "visits") -> None:
        super().__init__(in_keys=["position"], out_keys=[out_key])
        self.grid_size, self.cell_size = grid_size, cell_size

    def one_hot(self, position: torch.Tensor) -> torch.Tensor:
        n = self.grid_size
        flat = torch.zeros((*position.shape[:-1], n * n), dtype=position.dtype, device=position.device)
        flat.scatter_(-1, self._cell(position), 1.0)
        return flat.view(*position.shape[:-1], n, n)

    def visit(self, visits: torch.Tensor, position: torch.Tensor, *, inplace: bool = False) -> torch.Tensor:
        """``visits`` with one more visit to ``position``'s cell: one pass over the counts (none
        ``inplace``), where adding a :meth:`one_hot` makes a grid of zeros and adds it (the same values)."""
        flat, index = visits.flatten(-2), self._cell(position)
        ones = torch.ones((), dtype=visits.dtype, device=visits.device).expand(index.shape)
        flat = flat.scatter_add_(-1, index, ones) if inplace else flat.scatter_add(-1, index, ones)
        return flat.view_as(visits)

    def _cell(self, position: torch.Tensor) -> torch.Tensor:
        n = self.grid_size
        cell = torch.floor(position / self.cell_size).long().clamp(0, n - 1)  # off-map positions end episodes
        return (cell[..., 1] * n + cell[..., 0])[..., None]

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> TensorDictBase:
        visits = tensordict.get(self.out_keys[0], None)
        if visits is None:
            raise KeyError(f"VisitCounts needs {self.out_keys[0]!r} in the step's input (do not exclude it)")
        next_tensordict.set(self.out_keys[0], self.visit(visits, next_tensordict.get("position")))
        return next_tensordict

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        # Every row restarts here; on a partial reset TorchRL keeps the rows that go on.
        tensordict_reset.set(self.out_keys[0], self.one_hot(tensordict_reset.get("position")))
        return tensordict_reset

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        if self.out_keys[0] not in tensordict:
            raise KeyError(f"{self.out_keys[0]!r} must be given outside an env (the episode's visit counts)")
        return tensordict

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        position = observation_spec["position"]
        observation_spec[self.out_keys[0]] = Unbounded(
            shape=(*observation_spec.shape, self.grid_size, self.grid_size), dtype=position.dtype,
            device=position.device,
        )  # fmt: skip
        return observation_spec


class VisitPatch(ObservationTransform):
    """``visits_code`` ``[*B, P²]``: the visit counts around the robot, capped at ``cap`` and
    scaled to [0, 1] (cells beyond the border: 0)."""

    def __init__(self, patch_size: int, cell_size: float, cap: float = VISIT_CAP) -> None:
        super().__init__(in_keys=["visits", "position"], out_keys=["visits_code"])
        self.patch_size, self.cell_size, self.cap = patch_size, cell_size, cap

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        window = window_around(next_tensordict.get("visits"), next_tensordict.get("position"), self.patch_size,
                               self.cell_size, outside=0.0)  # fmt: skip
        next_tensordict.set(self.out_keys[0], (window.clamp(max=self.cap) / self.cap).flatten(-2))
        return next_tensordict

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        visits = observation_spec["visits"]
        observation_spec[self.out_keys[0]] = Bounded(
            0.0, 1.0, shape=(*observation_spec.shape, self.patch_size**2), dtype=visits.dtype, device=visits.device
        )
        return observation_spec


class GoalField(Transform):
    """``field_code`` ``[*B, P²]``: the octile distance to the goal over the P×P cells around the
    robot, relative to the robot's own cell, clipped to ±P//2 cells and scaled to [-1, 1]
    (unreachable cells and cells beyond the border: 1; everywhere 0 when the goal cannot be
    reached). What the local patch lacks: which way round a wall is shorter, and out of which door.

    The distances are over the cells occupied in every grid of the episode so far
    (``static_grid``): on a static map the grid itself; on a moving one the walls and the obstacles
    that have not moved off their cell yet. So the field is computed once at reset and changes only
    when a cell frees up, when it is relaxed from its last values (distances only shrink), batched
    over the robots that need it. With it are kept the route's moves down it (``goal_moves``,
    :func:`~aenav.task.octile.successors`, and ``goal_moves_current``, where they are), so that the
    route's waypoint (:class:`RouteDirection`) walks them instead of weighing each step's moves again.
    All four are carried in the tensordict, like the visit counts (:data:`STATE`); outside an env
    (``aenav.Policy``) the caller keeps them, or the field is the current grid's."""

    STATE = ("static_grid", "goal_field", "goal_moves", "goal_moves_current")
    """What an episode carries from step to step (what :meth:`start` and :meth:`advance` return)."""

    def __init__(self, patch_size: int, cell_size: float) -> None:
        super().__init__(in_keys=["grid", "position", "target"], out_keys=["field_code"])
        self.patch_size, self.cell_size = patch_size, cell_size

    def start(self, grid: torch.Tensor, target: torch.Tensor) -> tuple[torch.Tensor, ...]:
        """The :data:`STATE` of episodes that begin on ``grid``."""
        field = distance_field(grid, cell_of(target, self.cell_size, grid.shape[-1]))
        current = torch.ones(grid.shape[0], dtype=torch.bool, device=grid.device)
        return grid.clone(), field, successors(field, grid), current

    def advance(self, static: torch.Tensor, field: torch.Tensor, moves: torch.Tensor | None,
                current: torch.Tensor | None, grid: torch.Tensor,
                target: torch.Tensor) -> tuple[torch.Tensor, ...]:  # fmt: skip
        """The :data:`STATE` after a step onto ``grid``: cells free now leave ``static_grid``; the field
        is relaxed where that happened (the old field bounds the new one); the moves of rows whose
        field changed are stale, and the stale ones are redone when that is at most
        :data:`~aenav.task.octile.SUCCESSOR_CELLS` cells' work (a large batch on moving maps, whose
        fields change at nearly every step, weighs its route's moves step by step instead)."""
        n = grid.shape[-1]
        if moves is None or current is None:  # a caller without them: every row's are to be made
            moves = torch.zeros(grid.shape[0], (n + 2) ** 2, dtype=torch.long, device=grid.device)
            current = torch.zeros(grid.shape[0], dtype=torch.bool, device=grid.device)
        changed = (grid < static).flatten(1).any(1)  # a cell of the static grid has freed up
        now = static
        if changed.any():
            now = torch.minimum(static, grid)
            rows = changed.nonzero().squeeze(1)
            goal = cell_of(target[rows], self.cell_size, n)
            field = field.index_copy(0, rows, distance_field(now[rows], goal, bound=field[rows]))
            current = current & ~changed
        redo = (~current).nonzero().squeeze(1)
        if redo.numel() > 0 and redo.numel() * n * n <= SUCCESSOR_CELLS:
            moves = moves.index_copy(0, redo, successors(field[redo], now[redo]))
            current = torch.ones_like(current)
        return now, field, moves, current

    def code(self, field: torch.Tensor, position: torch.Tensor) -> torch.Tensor:
        half = self.patch_size // 2
        window = window_around(field, position, self.patch_size, self.cell_size, outside=math.inf).flatten(-2)
        own = window[..., half * self.patch_size + half, None]
        relative = ((window - own).clamp(-half, half) / half).nan_to_num(1.0)  # inf - finite = inf -> 1
        return torch.where(torch.isfinite(own), relative, torch.zeros_like(relative))

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> TensorDictBase:
        static, field = tensordict.get("static_grid", None), tensordict.get("goal_field", None)
        if static is None or field is None:
            raise KeyError("GoalField needs 'static_grid' and 'goal_field' in the step's input (do not exclude them)")
        moves, current = tensordict.get("goal_moves", None), tensordict.get("goal_moves_current", None)
        grid, target = next_tensordict.get("grid"), next_tensordict.get("target")
        return self._write(next_tensordict, *self.advance(static, field, moves, current, grid, target))

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        grid, target = tensordict_reset.get("grid"), tensordict_reset.get("target")
        mask = None if tensordict is None else tensordict.get("_reset", None)
        if mask is None:
            return self._write(tensordict_reset, *self.start(grid, target))
        # A partial reset: TorchRL keeps the rows that go on from before, so only the episodes
        # that restart get a field (it is not cheap); the other rows are placeholders.
        rows = mask.reshape(-1).nonzero().squeeze(1)
        n = grid.shape[-1]
        field = torch.full_like(grid, math.inf)
        moves = torch.zeros(*grid.shape[:-2], (n + 2) ** 2, dtype=torch.long, device=grid.device)
        current = torch.zeros(grid.shape[:-2], dtype=torch.bool, device=grid.device)
        _, field[rows], moves[rows], current[rows] = self.start(grid[rows], target[rows])
        return self._write(tensordict_reset, grid.clone(), field, moves, current)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        state = [tensordict.get(key, None) for key in self.STATE]
        if state[0] is None or state[1] is None:
            state = self.start(tensordict.get("grid"), tensordict.get("target"))
        return self._write(tensordict, *state)

    def _write(self, tensordict: TensorDictBase, *state: torch.Tensor | None) -> TensorDictBase:
        for key, value in zip(self.STATE, state, strict=True):
            if value is not None:
                tensordict.set(key, value)
        tensordict.set(self.out_keys[0], self.code(state[1], tensordict.get("position")))
        return tensordict

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        grid = observation_spec["grid"]
        batch = observation_spec.shape
        observation_spec["static_grid"] = grid.clone()
        observation_spec["goal_field"] = Unbounded(shape=grid.shape, dtype=grid.dtype, device=grid.device)
        cells = (grid.shape[-1] + 2) ** 2
        observation_spec["goal_moves"] = Unbounded(shape=(*batch, cells), dtype=torch.long, device=grid.device)
        observation_spec["goal_moves_current"] = Categorical(2, shape=batch, dtype=torch.bool, device=grid.device)
        observation_spec[self.out_keys[0]] = Bounded(
            -1.0, 1.0, shape=(*batch, self.patch_size**2), dtype=grid.dtype, device=grid.device
        )
        return observation_spec


def kept_moves(tensordict: TensorDictBase, batch_dims: int) -> tuple[torch.Tensor | None, torch.Tensor | None]:
    """:class:`GoalField`'s ``goal_moves`` and ``goal_moves_current`` as rows (what
    :func:`~aenav.task.route.route_heading` takes), or ``(None, None)`` where it did not write them."""
    moves, current = (tensordict.get(key, None) for key in ("goal_moves", "goal_moves_current"))
    if moves is None or current is None:
        return None, None
    return tuple(flat_rows([moves, current], batch_dims))


class RouteDirection(Transform):
    """``route_code`` ``[*B, 2]``: cos and sin of the heading from the robot to the next waypoint
    of the shortest route (:func:`aenav.task.route.route_heading`, over ``static_grid`` and
    ``goal_field`` of :class:`GoalField`, which must come first): the x-axis of a ``route_frame``
    action, which the field's window shows only implicitly."""

    def __init__(self, cell_size: float, clearance: float = ROUTE_CLEARANCE) -> None:
        super().__init__(in_keys=["goal_field", "static_grid", "position", "target"], out_keys=["route_code"])
        self.cell_size, self.clearance = cell_size, clearance

    def _call(self, tensordict: TensorDictBase) -> TensorDictBase:
        position = tensordict.get("position")
        batch = position.shape[:-1]
        flat = flat_rows([tensordict.get(key) for key in self.in_keys], len(batch))
        moves, current = kept_moves(tensordict, len(batch))
        heading = route_heading(*flat, self.cell_size, self.clearance, moves=moves, current=current).reshape(*batch)
        tensordict.set("route_code", torch.stack((heading.cos(), heading.sin()), -1).to(position.dtype))
        return tensordict

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        return self._call(tensordict_reset)

    forward = _call  # outside an env (aenav.Policy)

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        position = observation_spec["position"]
        observation_spec["route_code"] = Bounded(-1.0, 1.0, shape=position.shape, dtype=position.dtype,
                                                 device=position.device)  # fmt: skip
        return observation_spec


class PredictiveDirection(Transform):
    """``predictive_code`` ``[*B, 2]``: cos and sin of the heading of the ``predictive`` planner
    (:class:`aenav.planners.PredictivePlanner`: a space-time search against where obstacles can be,
    bounded from the last three grids), the x-axis of a ``predictive_frame`` action. The planner's
    memory of grids is held here, per robot: a step advances every robot's, a partial reset restarts
    only the episodes that begin; outside an env (``aenav.Policy``) :meth:`forward` advances all and
    the caller restarts robots whose episode is new (:meth:`restart`). With ``bounds_cell_size``
    (``obs.bounds``), also ``bound_cells`` ``[*B, 3·S·S]``: what the planner searched against, 1 to 3
    steps ahead, the S×S cells around the robot (:meth:`PredictivePlanner.searched_windows`)."""

    def __init__(self, map_size: float, step_size: float, *, bounds_cell_size: float | None = None,
                 risk: float = 0.0, depth: int = 3) -> None:  # fmt: skip
        bounds = bounds_cell_size is not None
        super().__init__(in_keys=["grid", "position", "target"],
                         out_keys=["predictive_code", *(["bound_cells"] if bounds else [])])  # fmt: skip
        from aenav.planners.predictive import PredictivePlanner  # the planners import the task, not this

        self.planner = PredictivePlanner(map_size=map_size, step_size=step_size, risk=risk, depth=depth)
        self.bounds = bounds
        if bounds:
            self._width = bound_width(step_size, bounds_cell_size)

    def restart(self, rows: torch.Tensor | None = None) -> None:
        """Forget the grids of the robots ``rows`` (all with ``None``)."""
        if rows is None:
            self.planner.reset()
        elif rows.numel():
            self.planner.restart(rows)

    def memory(self) -> dict:
        """The planner's grids (a training checkpoint saves them: a resumed run plans as before)."""
        return self.planner.history.state_dict()

    def load_memory(self, state: dict, device: torch.device | str = "cpu") -> None:
        self.planner.history.load_state_dict(state, device)

    def _write(self, tensordict: TensorDictBase, heading: torch.Tensor, bounds: torch.Tensor | None) -> TensorDictBase:
        dtype = tensordict.get("position").dtype
        tensordict.set(self.out_keys[0], torch.stack((heading.cos(), heading.sin()), -1).to(dtype))
        if self.bounds:
            tensordict.set(self.out_keys[1], bounds.reshape(*heading.shape, -1).to(dtype))
        return tensordict

    def _searched(self, position: torch.Tensor) -> torch.Tensor | None:
        return self.planner.searched_windows(position).flatten(1) if self.bounds else None

    def _inputs(self, tensordict: TensorDictBase) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        batch = tensordict.get("position").shape[:-1]
        return tuple(flat_rows([tensordict.get(key) for key in self.in_keys], len(batch)))

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        batch = tensordict.get("position").shape[:-1]
        grid, position, target = self._inputs(tensordict)
        heading = self.planner.act(grid, position, target)
        return self._write(tensordict, heading.reshape(*batch), self._searched(position))

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> TensorDictBase:
        return self.forward(next_tensordict)

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        mask = None if tensordict is None else tensordict.get("_reset", None)
        if mask is None:
            self.restart()
            return self.forward(tensordict_reset)
        # A partial reset: TorchRL keeps the rows that go on, so only the restarted episodes plan
        # (the other rows are placeholders) and only their memory takes the new grid.
        rows = mask.reshape(-1).nonzero().squeeze(1)
        grid, position, target = self._inputs(tensordict_reset)
        heading = torch.zeros(position.shape[0], device=position.device)
        bounds = torch.zeros(position.shape[0], self._width, device=position.device) if self.bounds else None
        if rows.numel():
            self.restart(rows)
            heading[rows] = self.planner.act_rows(grid, position, target, rows)
            if self.bounds:
                bounds[rows] = self._searched(position[rows])
        return self._write(tensordict_reset, heading.reshape(tensordict_reset.get("position").shape[:-1]), bounds)

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        position = observation_spec["position"]
        observation_spec[self.out_keys[0]] = Bounded(-1.0, 1.0, shape=position.shape, dtype=position.dtype,
                                                     device=position.device)  # fmt: skip
        if self.bounds:
            shape = (*position.shape[:-1], self._width)
            observation_spec[self.out_keys[1]] = Bounded(0.0, 1.0, shape=shape, dtype=position.dtype,
                                                         device=position.device)  # fmt: skip
        return observation_spec


def bound_width(step_size: float, cell_size: float) -> int:
    """The width of ``bound_cells``: one S×S window per step of the predictive planner's horizon."""
    from aenav.planners.predictive import HORIZON, window_side

    return HORIZON * window_side(step_size, cell_size) ** 2


def transform_memories(transform: Transform) -> dict[str, dict]:
    """The memories held by the transforms of an env's chain (``memory()``), by position in it."""
    return {name: t.memory() for name, t in _with_memory(transform)}


def load_transform_memories(transform: Transform, memories: dict[str, dict], device: torch.device | str) -> None:
    for name, t in _with_memory(transform):
        if name in memories:
            t.load_memory(memories[name], device)


def _with_memory(transform: Transform, prefix: str = "") -> list[tuple[str, Transform]]:
    if isinstance(transform, Compose):
        return [m for i, t in enumerate(transform.transforms) for m in _with_memory(t, f"{prefix}{i}.")]
    return [(prefix.rstrip("."), transform)] if hasattr(transform, "memory") else []


def pose_norm(map_size: float) -> ObservationNorm:
    """Position and target from [0, L] to [-1, 1], as new keys (the metres stay for evaluation)."""
    return ObservationNorm(
        loc=-1.0, scale=2.0 / map_size, in_keys=list(POSE_KEYS), out_keys=list(NORMALISED_POSE_KEYS),
        standard_normal=False,
    )  # fmt: skip


def observation_transforms(
    kind: str,
    *,
    map_size: float,
    cell_size: float,
    encoder: nn.Module | None,
    code_size: int,
    patch_size: int = 15,
    pose: str = "absolute",
    history: int = 1,
    visits: bool = False,
    field: bool = False,
    route: bool = False,
    route_clearance: float = ROUTE_CLEARANCE,
    grid_size: int | None = None,
    predictive: bool = False,
    step_size: float | None = None,
    bounds: bool = False,
    predictive_risk: float = 0.0,
    predictive_depth: int = 3,
) -> Compose:
    """The chain that builds ``observation`` = [pose features, grid features] for ``obs=kind``
    (``code_size`` is the width of one frame's grid features): an autoencoder's code under
    ``grid_code`` (``paper``, ``ego``), raw cells under ``grid_cells`` (``raw``, ``local``)."""
    steps: list[Transform] = []
    feature_keys = ["grid_code" if kind in AE_KINDS else "grid_cells"]
    if kind == "ego":
        steps += [EgoPatch(patch_size, cell_size), GridEncoder(encoder, code_size, in_key="ego_patch")]
    elif kind == "local":
        steps += [EgoPatch(patch_size, cell_size), GridEncoder(None, patch_size**2, in_key="ego_patch")]
        if history == 2:
            steps += [
                PreviousGrid(),
                EgoPatch(patch_size, cell_size, in_key="grid_prev", out_key="ego_patch_prev"),
                GridEncoder(None, patch_size**2, in_key="ego_patch_prev", out_key="grid_cells_prev"),
            ]
            feature_keys.append("grid_cells_prev")
    elif kind == "paper":
        steps.append(GridEncoder(encoder, code_size))
    elif kind == "raw":
        steps.append(GridEncoder(None, code_size))
    else:
        raise ValueError(f"unknown obs kind {kind!r}")
    if visits:
        if grid_size is None:
            raise ValueError("visits=True needs the grid size")
        steps += [VisitCounts(grid_size, cell_size), VisitPatch(patch_size, cell_size)]
    if field:  # real-valued: laid out with the pose features, before the cells (ObservationLayout)
        steps.append(GoalField(patch_size, cell_size))
    if route:
        if not field:
            raise ValueError("route=True reads the goal's distance field: it needs field=True")
        steps.append(RouteDirection(cell_size, route_clearance))
    if predictive:
        if step_size is None:
            raise ValueError("predictive=True needs the robot's step size")
        steps.append(PredictiveDirection(map_size, step_size, bounds_cell_size=cell_size if bounds else None,
                                         risk=predictive_risk, depth=predictive_depth))  # fmt: skip
        if bounds:
            feature_keys.append("bound_cells")
    elif bounds:
        raise ValueError("bounds=True shows the predictive planner's bounds: it needs predictive=True")
    if visits:  # counts after every 0/1 cell (ObservationLayout)
        feature_keys.append("visits_code")
    if pose == "absolute":
        steps.append(pose_norm(map_size))
        pose_keys = list(NORMALISED_POSE_KEYS)
    elif pose == "relative":
        steps.append(GoalFeatures(map_size, cell_size))
        pose_keys = ["goal_features"]
    else:
        raise ValueError(f"unknown pose features {pose!r}")
    if field:
        pose_keys.append("field_code")
    if route:
        pose_keys.append("route_code")
    if predictive:
        pose_keys.append("predictive_code")
    steps.append(CatTensors(in_keys=[*pose_keys, *feature_keys], out_key="observation", del_keys=False, sort=False))
    return Compose(*steps)


INTERMEDIATE_KEYS = (
    "grid_code", "grid_cells", "grid_cells_prev", "ego_patch", "ego_patch_prev", "grid_prev", "visits_code",
    "field_code", "route_code", "bound_cells",
)  # fmt: skip
"""What the chain writes on the way to ``observation`` (dropped before a collector carries it;
``predictive_code`` stays: a ``predictive_frame`` action reads it, and no later step can rebuild it)."""


@dataclass(frozen=True)
class ObservationLayout:
    """How ``observation`` is laid out by :func:`observation_transforms`: ``floats`` real-valued
    features first (pose, autoencoder codes), then ``cells`` 0/1 grid cells (raw grid or patches),
    then ``counts`` visit counts stored as k / ``cap``. What a replay buffer needs to store it compactly."""

    floats: int
    cells: int = 0
    counts: int = 0
    cap: float = VISIT_CAP


def observation_layout(
    kind: str, *, code_size: int, patch_size: int = 15, pose: str = "absolute", history: int = 1,
    visits: bool = False, field: bool = False, route: bool = False, predictive: bool = False, bound_cells: int = 0,
) -> ObservationLayout:  # fmt: skip
    """The layout of the observation that :func:`observation_transforms` builds with the same arguments
    (``bound_cells``: the width of ``bound_cells``, 0 without ``bounds``)."""
    raw = kind not in AE_KINDS  # the grid features are the cells themselves
    cells = (code_size if raw else 0) + (patch_size**2 if history == 2 else 0) + bound_cells
    floats = (
        POSE_DIMS[pose]
        + (patch_size**2 if field else 0)
        + (2 if route else 0)
        + (2 if predictive else 0)
        + (0 if raw else code_size)
    )
    return ObservationLayout(floats=floats, cells=cells, counts=patch_size**2 if visits else 0)
