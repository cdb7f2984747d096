"""Schemas of the training run: the loop, evaluation and the convergence rule."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class LoopConfig:
    num_envs: int = 8
    """Robots stepped together by the collector (one batched ``NavEnv``)."""
    frames_per_batch: int = 64
    updates_per_batch: int = 64
    """Gradient updates after each collected batch: 64 per 64 frames = one update per
    env step, as in the paper's step-by-step DDPG."""
    total_frames: int = 300_000
    eval_every: int = 10_000
    """Evaluate every this many frames (and at the end)."""
    eval_episodes: int = 200
    eval_seed: int = 1_000_000_007
    """Evaluation maps are the episodes of this seed: disjoint from training seeds (small ints)."""
    checkpoint_every: int = 50_000
    """Write ``<run dir>/checkpoint.pt`` (atomically) every this many frames, and at the end."""
    keep_checkpoints: bool = False
    """Also keep every periodic checkpoint as ``<run dir>/checkpoints/frames_<N>.pt``."""
    threads: int = 2
    compile: bool = True
    """``torch.compile`` the agent's losses (both halves of one update in one graph): updates near
    bare-torch speed after a one-off compile of some seconds (``python -m aenav.bench.ddpg_updates``);
    the same updates as eager up to float reordering. ``false`` for runs too short to earn it back."""
    compact_buffer: bool = True
    """Store the replay buffer's observations compactly (0/1 cells and visit counts as uint8), as float32
    again when sampled: the same batches, a fraction of the memory and of the checkpoint."""
    link_next: bool = True
    """With ``compact_buffer`` (no effect without it): store each next observation once, as a link to the
    frame whose observation it is (``aenav.training.buffer.LinkedTransitions``): the same batches again,
    about half the memory."""

    def __post_init__(self) -> None:
        for key in ("num_envs", "frames_per_batch", "total_frames", "eval_every", "eval_episodes", "threads",
                    "checkpoint_every"):  # fmt: skip
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"train.{key} must be a positive integer, got {value!r}")
        if self.updates_per_batch < 0:
            raise ValueError(f"train.updates_per_batch must be ≥ 0, got {self.updates_per_batch}")
        if self.frames_per_batch % self.num_envs:
            raise ValueError(
                f"train.frames_per_batch={self.frames_per_batch} must be a multiple of train.num_envs={self.num_envs}"
            )


@dataclass
class ConvergenceConfig:
    """Converged = the first evaluation whose success rate reaches ``success`` and stays
    there for ``hold`` evaluations in a row (the run's clock, frames and episodes are
    read at the first of them)."""

    success: float = 0.9
    hold: int = 3

    def __post_init__(self) -> None:
        if not 0 < self.success <= 1:
            raise ValueError(f"convergence.success must be in (0, 1], got {self.success}")
        if self.hold < 1:
            raise ValueError(f"convergence.hold must be ≥ 1, got {self.hold}")
