"""Training checkpoints: everything a run needs to go on after a crash or ``kill -9``.

Saved at batch boundaries, atomically (:func:`aenav.io.atomic_torch_save`): the loss
module (actor, critic and both targets), the optimiser, the update counter, the
exploration state, the replay buffer, the counters and evaluation history, the
convergence tracker, the resolved config, torch's global RNG state (exploration noise
and replay sampling), and the episodes in flight: the env's state and generator, what its
transforms remember (the predictive planner's grids) and the collector's carrier (the next
observation, step counts, returns). A resumed run takes the same steps as one that was never
stopped.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch

from aenav.compat import migrate
from aenav.encoders.transforms import load_transform_memories, transform_memories
from aenav.io import atomic_torch_save, load_versioned
from aenav.training.torchrl_compat import collector_carrier, load_collector_carrier

FORMAT = "aenav-training-checkpoint"
VERSION = 1


def save_training_state(path: Path, *, agent, buffer, progress, tracker, env, collector, config: dict) -> Path:
    payload = {
        "format": FORMAT,
        "version": VERSION,
        "config": config,
        "loss": agent.loss.state_dict(),
        "optimiser": agent.optimiser.state_dict(),
        "updates": agent.updates,
        "exploration_episodes": int(agent.exploration.episodes),
        "buffer": buffer.state_dict(),
        "progress": progress.state(),
        "tracker": {"streak": tracker.streak, "converged": tracker.converged},
        "rng": torch.get_rng_state(),
        "env": env.base_env.snapshot(),
        "transforms": transform_memories(env.transform),  # what a transform remembers (obs.predictive's grids)
        "carrier": collector_carrier(collector),
    }
    return atomic_torch_save(payload, path)


def load_training_state(path: str | Path) -> dict[str, Any]:
    # Not weights-only: the replay buffer's state holds TorchRL objects (it is our own file).
    payload, path = load_versioned(path, file_name="checkpoint.pt", fmt=FORMAT, version=VERSION,
                                   what="training checkpoint", weights_only=False)  # fmt: skip
    payload["path"] = path
    # Checkpoints written before the compact replay buffer hold float32 observations: resume them so.
    payload["config"]["train"].setdefault("compact_buffer", False)
    payload["config"]["train"].setdefault("link_next", False)  # nor, before it, linked next observations
    migrate(payload["config"])  # agent.{action, reward, ...} moved to env, ae.{kind, pose, ...} to obs
    return payload


def restore_learner(state: dict, *, agent, buffer, progress, tracker) -> None:
    """Networks, optimiser, buffer, counters: everything but the episodes in flight."""
    agent.loss.load_state_dict(state["loss"])
    agent.optimiser.load_state_dict(state["optimiser"])
    agent.updates = state["updates"]
    agent.exploration.set_episodes(state["exploration_episodes"])
    buffer.load_state_dict(state["buffer"])
    progress.load(state["progress"])
    tracker.streak, tracker.converged = state["tracker"]["streak"], state["tracker"]["converged"]


def restore_episodes(state: dict, *, env, collector) -> None:
    """The episodes in flight and the RNGs; call it after the collector is built (building it
    resets the env, which draws from the env's generator)."""
    env.base_env.restore(state["env"])
    load_transform_memories(env.transform, state.get("transforms", {}), env.device)
    load_collector_carrier(collector, state["carrier"])
    torch.set_rng_state(state["rng"])


def parameter_checksum(agent) -> float:
    """A cheap fingerprint of every online and target parameter (for logs and tests)."""
    return float(sum(p.double().sum() for p in agent.loss.state_dict().values() if p.is_floating_point()))
