"""Reading what an older aenav saved (run configs in training checkpoints, policy files): each
rename of a config key is undone here, once, so every loader sees today's layout."""

from __future__ import annotations

from aenav.encoders.config import migrate_features
from aenav.envs.config import migrate_learning


def migrate(config: dict) -> dict:
    """``config`` in today's layout: the action and the training reward moved from ``agent`` to
    ``env``, the observation from ``ae`` to ``obs``. Idempotent; changes ``config`` in place."""
    return migrate_features(migrate_learning(config))
