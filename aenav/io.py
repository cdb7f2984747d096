"""Atomic file writes: a temporary file in the same folder, fsync, then ``os.replace``,
so a crash or a ``kill -9`` never leaves half a file under the real name."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

import torch


def atomic_torch_save(payload: Any, path: str | Path) -> Path:
    return _atomic_write(path, "wb", lambda handle: torch.save(payload, handle))


def atomic_write_text(text: str, path: str | Path) -> Path:
    return _atomic_write(path, "w", lambda handle: handle.write(text))


def _atomic_write(path: str | Path, mode: str, write: Callable[[IO], object]) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, mode) as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, 0o644)  # mkstemp makes 0600; results and checkpoints are meant to be shared
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def load_versioned(path: str | Path, *, file_name: str, fmt: str, version: int, what: str,
                   weights_only: bool = True) -> tuple[dict, Path]:  # fmt: skip
    """Load a ``{"format": fmt, "version": version, ...}`` file (or ``file_name`` inside a
    folder), or raise an error that says what is wrong with it: missing, unreadable
    (truncated, corrupt) or another kind of file."""
    path = Path(path)
    if path.is_dir():
        path = path / file_name
    if not path.is_file():
        raise FileNotFoundError(f"{what} not found: {path}")
    try:
        payload = torch.load(path, map_location="cpu", weights_only=weights_only)
    except Exception as err:
        raise ValueError(f"{path} is not a readable {what} (truncated or corrupt?): {err}") from err
    if not isinstance(payload, dict) or payload.get("format") != fmt or payload.get("version") != version:
        raise ValueError(f"{path} is not an aenav {what} ({fmt} v{version})")
    return payload, path
