"""``aenav.Policy``: a trained planner that a robot's own code calls, in real time.

    policy = aenav.Policy.load("outputs/train/.../agent.pt")
    policy.reset(batch_size=1)
    heading = policy.act(grid, position, target)   # [B, N, N] 0/1, [B, 2] m, [B, 2] m -> [B] rad

Conventions are the task's (docs/task.md): ``grid[b, i, j]`` is row i ↔ y (row 0 at the
bottom), column j ↔ x; positions in metres in [0, L]²; the heading in [-π, π]. The file
(``agent.pt``, written by ``train.py``) is self-contained: the actor, the encoder's
weights and the configs that shape the observation. No Hydra, no wandb, CPU by default.
"""

from __future__ import annotations

import math
from dataclasses import asdict, fields
from pathlib import Path

import torch
from tensordict import TensorDict
from torchrl.data import Bounded

from aenav.agents.networks import make_actor
from aenav.compat import migrate
from aenav.encoders.checkpoint import AECheckpoint, model_from_payload, model_payload
from aenav.encoders.config import ObsConfig
from aenav.encoders.transforms import GoalField, PredictiveDirection, VisitCounts
from aenav.envs.action import HeadingFromVector
from aenav.envs.factory import feature_transforms
from aenav.io import atomic_torch_save, load_versioned
from aenav.task import NavConfig

FORMAT = "aenav-policy"
VERSION = 1


class Policy:
    """A deterministic trained actor behind the observation transforms it was trained with."""

    def __init__(self, payload: dict, device: str | torch.device = "cpu", path: Path | None = None) -> None:
        payload = migrate(payload)  # files from before the obs group load as they did
        env, obs, agent = payload["env"], ObsConfig(**payload["obs"]), payload["agent"]
        nav = NavConfig(**{f.name: env[f.name] for f in fields(NavConfig) if f.name in env})
        self.path = path
        self.device = torch.device(device)
        self.grid_size, self.map_size, self.step_size = nav.grid_size, nav.map_size, nav.step_size
        checkpoint = None
        if payload["encoder"] is not None:
            checkpoint = AECheckpoint(model_from_payload(payload["encoder"]), payload["encoder"]["config"])
        # Files from before env.route_clearance were trained on the clearance-free route.
        clearance = env.get("route_clearance", 0.0)
        self.transforms = feature_transforms(nav, obs, checkpoint, clearance).to(self.device)
        self.history = obs.history
        self.visit_counter = next((t for t in self.transforms if isinstance(t, VisitCounts)), None)
        self.goal_field = next((t for t in self.transforms if isinstance(t, GoalField)), None)
        self.predictive = next((t for t in self.transforms if isinstance(t, PredictiveDirection)), None)
        self._previous: torch.Tensor | None = None
        self._visits: torch.Tensor | None = None
        self._field: tuple[torch.Tensor, ...] | None = None  # GoalField.STATE
        self._target: torch.Tensor | None = None  # each robot's target at the last call
        # The action parameterisation is the env's; older files keep it under agent, the oldest nowhere.
        action = env.get("action", agent.get("action", "heading"))
        cell = nav.map_size / nav.grid_size
        self.to_heading = None if action == "heading" else HeadingFromVector(action, cell, clearance=clearance)
        action_spec = (
            Bounded(-math.pi, math.pi, shape=(1,), device=self.device)
            if self.to_heading is None
            else Bounded(-1.0, 1.0, shape=(2,), device=self.device)
        )
        # The observation's width, as the transforms make it (one dummy robot).
        empty = torch.zeros(1, nav.grid_size, nav.grid_size, device=self.device)
        point = torch.full((1, 2), nav.map_size / 3, device=self.device)
        obs_dim = self._observe(empty, point, 2 * point)["observation"].shape[-1]
        self.actor = make_actor(obs_dim, action_spec, agent["actor_hidden"], agent["actor_activation"])
        self.actor.load_state_dict(payload["actor"])
        self.actor.to(self.device).eval()
        self.reset()

    @classmethod
    def load(cls, path: str | Path, device: str | torch.device = "cpu") -> Policy:
        payload, path = load_versioned(path, file_name="agent.pt", fmt=FORMAT, version=VERSION, what="policy file")
        return cls(payload, device, path)

    def reset(self, batch_size: int | None = None) -> None:
        """Start new episodes: forget the previous grid (``obs.history=2``), the visit counts
        (``obs.visits``), the goal's distance field (``obs.field``) and the predictive planner's grids
        (``obs.predictive``). Policies with any of them keep
        per-robot memory between calls to :meth:`act`, so call this before each new batch of episodes
        (a robot given a new target also starts afresh, alone)."""
        self._previous = self._visits = self._field = self._target = None
        if self.predictive is not None:
            self.predictive.restart()

    def keep(self, mask: torch.Tensor) -> None:
        """Go on with the robots of ``mask`` ``[B]`` only, their memories intact (the evaluation's
        rollout calls it when other robots' episodes end, so that it plans only for those running)."""
        if self._target is None:
            return
        self._target = self._target[mask]
        if self._previous is not None:
            self._previous = self._previous[mask]
        if self._visits is not None:
            self._visits = self._visits[mask]
        if self._field is not None:
            self._field = tuple(x[mask] for x in self._field)
        if self.predictive is not None:
            self.predictive.planner.keep(mask)

    @torch.inference_mode()
    def act(self, grid: torch.Tensor, position: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        """Headings ``[B]`` (radians) for grids ``[B, N, N]`` and positions/targets ``[B, 2]`` (metres).

        Runs in inference mode (no autograd bookkeeping): the headings are plain values."""
        grid, position, target = self._checked(grid, position, target)
        td = self._observe(grid, position, target)
        # The actor's two modules by hand (make_actor's MLP, then its TanhModule): TensorDictModule's
        # write of a plain tensor looks pandas up on every call (tensordict 0.14.3), a tenth of a
        # millisecond of a one-robot call; the same values.
        body, squash = self.actor[0], self.actor[1]
        td.set(body.out_keys[0], body.module(td.get(body.in_keys[0])))
        action = squash(td).get("action")
        return (action if self.to_heading is None else self.to_heading.heading(action, td))[:, 0]

    def _observe(self, grid: torch.Tensor, position: torch.Tensor, target: torch.Tensor) -> TensorDict:
        td = TensorDict({"grid": grid, "position": position, "target": target}, batch_size=[grid.shape[0]])
        # A robot whose target changed starts a new episode: its memories restart, the others' go on
        # (all restart on a first call or when the batch changes).
        fresh = self._target is None or self._target.shape != target.shape
        changed = None if fresh else (self._target != target).any(-1)
        new = None if fresh else changed.nonzero().squeeze(1)
        self._target = target.clone()
        if self.history > 1:  # the grid one call ago; the current one where an episode starts
            previous = grid if fresh else self._previous.index_copy(0, new, grid[new])
            td.set("grid_prev", previous)
            self._previous = grid.clone()
        if self.visit_counter is not None:
            if fresh:
                self._visits = self.visit_counter.one_hot(position)
            else:  # the Policy's own counts, so in place: the new episodes' start from none
                visits = self._visits.index_fill_(0, new, 0.0) if new.numel() else self._visits
                self._visits = self.visit_counter.visit(visits, position, inplace=True)
            td.set("visits", self._visits)
        if self.goal_field is not None:
            if fresh or new.numel() == grid.shape[0]:  # every episode (re)starts
                state = self.goal_field.start(grid, target)
            elif new.numel() == 0:
                state = self.goal_field.advance(*self._field, grid, target)
            else:  # the others go on from their fields, the new episodes start theirs
                # Every row advances (the few new ones' work is thrown away), which spares gathering
                # the others' state and writing it back; the new rows are then overwritten in place
                # (the state is the Policy's own).
                state = self.goal_field.advance(*self._field, grid, target)
                restarted = self.goal_field.start(grid[new], target[new])
                state = tuple(x.index_copy_(0, new, y) for x, y in zip(state, restarted, strict=True))
            self._field = state
            td.update(dict(zip(GoalField.STATE, state, strict=True)))
        if self.predictive is not None:  # its grids are held by the transform itself, which advances all
            self.predictive.restart(None if fresh else new)
        return self.transforms(td)

    def _checked(self, grid, position, target) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        for name, value in (("grid", grid), ("position", position), ("target", target)):
            if not torch.is_tensor(value):
                raise ValueError(f"{name} must be a torch tensor, got {type(value).__name__}")
        n = self.grid_size
        if grid.dim() != 3 or tuple(grid.shape[1:]) != (n, n):
            raise ValueError(f"grid must be [B, {n}, {n}] for this policy, got shape {tuple(grid.shape)}")
        batch = grid.shape[0]
        for name, value in (("position", position), ("target", target)):
            if tuple(value.shape) != (batch, 2):
                raise ValueError(f"{name} must be [{batch}, 2] (x, y in metres), got shape {tuple(value.shape)}")
            if not value.is_floating_point():
                raise ValueError(f"{name} must be a floating-point tensor, got {value.dtype}")
        if grid.dtype != torch.bool and not grid.is_floating_point() and grid.dtype != torch.uint8:
            raise ValueError(f"grid must be float, bool or uint8 (0/1), got {grid.dtype}")
        grid = grid.to(self.device, torch.float32)
        # The values in one test, read once (a one-robot call is a few hundred small ops): NaN fails
        # every comparison and ±inf the map's, so "in [0, L]" holds iff the point is finite and on the
        # map; within [0, 1], Σg² = Σg exactly iff every value is 0 or 1 (sums of ones are exact in
        # float32 below 2^24 cells), with reductions only (no full-size temporaries).
        low, high = torch.aminmax(grid)
        flat = grid.reshape(-1)
        ok = (low >= 0) & (high <= 1) & (torch.dot(flat, flat) == flat.sum())
        for value in (position, target):
            ok &= ((value >= 0) & (value <= self.map_size)).all()
        if not ok:
            self._explain(low, high, position, target)
        return grid, position.to(self.device, torch.float32), target.to(self.device, torch.float32)

    def _explain(self, low: torch.Tensor, high: torch.Tensor, position: torch.Tensor, target: torch.Tensor) -> None:
        """Raise the error that names what :meth:`_checked`'s one test of the values found wrong."""
        for name, value in (("position", position), ("target", target)):
            if not torch.isfinite(value).all():
                raise ValueError(f"{name} contains NaN or inf")
            outside = ((value < 0) | (value > self.map_size)).any(-1)
            if outside.any():
                row = int(outside.nonzero()[0, 0])
                raise ValueError(
                    f"{name} must lie in the map [0, {self.map_size:g}]² (metres); row {row} is {value[row].tolist()}"
                )
        if torch.isnan(low) or torch.isnan(high):
            raise ValueError("grid contains NaN")
        raise ValueError("grid must hold only 0 (free) and 1 (occupied)")


def save_policy(
    path: str | Path, actor, *, env, obs, ae, agent, checkpoint: AECheckpoint | None, summary: dict
) -> Path:
    """Write what :class:`Policy` loads (``train.py``'s ``agent.pt``): the actor's weights, the
    encoder's (``None`` for ``obs=raw|local``), and the env / obs / ae / agent configs (dataclasses)."""
    payload = {
        "format": FORMAT, "version": VERSION, "actor": actor.state_dict(),
        "env": asdict(env), "obs": asdict(obs), "ae": asdict(ae), "agent": asdict(agent),
        "encoder": None if checkpoint is None else {**model_payload(checkpoint.model), "config": checkpoint.config},
        "summary": summary,
    }  # fmt: skip
    return atomic_torch_save(payload, path)
