"""Training checkpoints: everything a run needs to go on after a crash or ``kill -9``.

Saved at batch boundaries, atomically (:func:`aenav.io.atomic_torch_save`): the loss
module (actor, critic and both targets), the optimiser, the update counter, the
exploration state, the replay buffer, the counters and evaluation history, the
convergence tracker, the resolved config, and the RNG states (torch's global one,
which drives exploration noise and replay sampling, and the training env's). Episodes
that were in flight when the checkpoint was written start afresh on resume.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch

from aenav.io import atomic_torch_save

FORMAT = "aenav-training-checkpoint"
VERSION = 1


def save_training_state(path: Path, *, agent, buffer, progress, tracker, env_generator, config: dict) -> Path:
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
        "rng": {"torch": torch.get_rng_state(), "env": env_generator.get_state()},
    }
    return atomic_torch_save(payload, path)


def load_training_state(path: str | Path) -> dict[str, Any]:
    path = Path(path)
    if path.is_dir():
        path = path / "checkpoint.pt"
    if not path.is_file():
        raise FileNotFoundError(f"training checkpoint not found: {path}")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as err:
        raise ValueError(f"{path} is not a readable training checkpoint (truncated or corrupt?): {err}") from err
    if not isinstance(payload, dict) or payload.get("format") != FORMAT or payload.get("version") != VERSION:
        raise ValueError(f"{path} is not an aenav training checkpoint (format {FORMAT} v{VERSION})")
    payload["path"] = path
    return payload


def restore_training_state(state: dict, *, agent, buffer, progress, tracker, env_generator) -> None:
    agent.loss.load_state_dict(state["loss"])
    agent.optimiser.load_state_dict(state["optimiser"])
    agent.updates = state["updates"]
    agent.exploration.set_episodes(state["exploration_episodes"])
    buffer.load_state_dict(state["buffer"])
    progress.load(state["progress"])
    tracker.streak, tracker.converged = state["tracker"]["streak"], state["tracker"]["converged"]
    torch.set_rng_state(state["rng"]["torch"])
    env_generator.set_state(state["rng"]["env"])


def parameter_checksum(agent) -> float:
    """A cheap fingerprint of every online and target parameter (for logs and tests)."""
    return float(sum(p.double().sum() for p in agent.loss.state_dict().values() if p.is_floating_point()))
