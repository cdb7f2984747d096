"""Autoencoder checkpoints: weights + the config that made them + their test metrics.

Writes are atomic (:func:`aenav.io.atomic_torch_save`). Loading checks the format
and, against an env or a config, says exactly which field does not match.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import torch

from aenav.encoders.autoencoder import StackedAutoencoder
from aenav.encoders.config import AEConfig
from aenav.io import atomic_torch_save

FORMAT = "aenav-autoencoder"
VERSION = 1


@dataclass
class AECheckpoint:
    model: StackedAutoencoder
    config: dict[str, Any]  # AEConfig.identity() of the run that made it
    metrics: dict[str, Any] = field(default_factory=dict)
    path: Path | None = None

    @property
    def kind(self) -> str:
        return self.config["kind"]

    def check_matches(self, *, grid_size: int | None = None, ae: AEConfig | None = None) -> None:
        """Raise ``ValueError`` listing every field that differs from the env or config."""
        problems = []
        if grid_size is not None and self.config["grid_size"] != grid_size:
            problems.append(f"grid_size: checkpoint {self.config['grid_size']}, env {grid_size}")
        if ae is not None:
            wanted = ae.identity()
            for key in sorted(set(wanted) | set(self.config)):
                if wanted.get(key) != self.config.get(key):
                    problems.append(f"{key}: checkpoint {self.config.get(key)!r}, config {wanted.get(key)!r}")
        if problems:
            where = f" {self.path}" if self.path else ""
            raise ValueError(f"autoencoder checkpoint{where} does not match: " + "; ".join(problems))

    def check_compatible(self, grid_size: int, ae: AEConfig) -> None:
        """Raise unless this checkpoint can serve ``ae`` on a ``grid_size`` env: same kind,
        grid size, layer sizes and (for ``ego``) patch size. Training settings may differ."""
        problems = self._input_problems(grid_size, ae.kind, ae.patch_size)
        for key in ("hidden", "code_size"):  # the architecture, which fixes the observation's width
            if self.config.get(key) != getattr(ae, key):
                problems.append(f"{key}: checkpoint {self.config.get(key)}, config {getattr(ae, key)}")
        self._raise(problems)

    def check_input(self, grid_size: int, kind: str, patch_size: int) -> None:
        """Raise unless this checkpoint reads what ``obs=kind`` feeds it on a ``grid_size`` env."""
        self._raise(self._input_problems(grid_size, kind, patch_size))

    def _input_problems(self, grid_size: int, kind: str, patch_size: int) -> list[str]:
        problems = []
        if self.config["grid_size"] != grid_size:
            problems.append(f"grid_size: checkpoint {self.config['grid_size']}, env {grid_size}")
        if self.kind != kind:
            problems.append(f"kind: checkpoint {self.kind!r}, config {kind!r}")
        elif kind == "ego" and self.config.get("patch_size") != patch_size:
            problems.append(f"patch_size: checkpoint {self.config.get('patch_size')}, config {patch_size}")
        return problems

    def _raise(self, problems: list[str]) -> None:
        if problems:
            raise ValueError(f"autoencoder checkpoint {self.path} does not fit: " + "; ".join(problems))


def model_payload(model: StackedAutoencoder) -> dict[str, Any]:
    """The model's sizes and weights: what rebuilds it (:func:`model_from_payload`)."""
    return {
        "model": {"input_dim": model.input_dim, "hidden": model.hidden, "code_size": model.code_size},
        "state_dict": {k: v.detach().cpu() for k, v in model.state_dict().items()},
    }


def model_from_payload(payload: dict[str, Any]) -> StackedAutoencoder:
    spec = payload["model"]
    model = StackedAutoencoder(spec["input_dim"], spec["hidden"], spec["code_size"])
    model.load_state_dict(payload["state_dict"])
    return model.eval()


def save_checkpoint(path: str | Path, model: StackedAutoencoder, cfg: AEConfig, metrics: dict[str, Any]) -> Path:
    payload = {"format": FORMAT, "version": VERSION, "config": cfg.identity(), **model_payload(model),
               "metrics": metrics}  # fmt: skip
    return atomic_torch_save(payload, path)


def load_checkpoint(path: str | Path, map_location: str | torch.device = "cpu") -> AECheckpoint:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"autoencoder checkpoint not found: {path}")
    try:
        payload = torch.load(path, map_location=map_location, weights_only=True)
    except Exception as err:
        raise ValueError(f"{path} is not a readable autoencoder checkpoint (truncated or corrupt?): {err}") from err
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise ValueError(
            f"{path} is not an aenav autoencoder checkpoint (format {payload.get('format')!r})"
            if isinstance(payload, dict)
            else f"{path} is not an aenav autoencoder checkpoint"
        )
    if payload.get("version") != VERSION:
        raise ValueError(f"{path}: checkpoint version {payload.get('version')} is not supported (expected {VERSION})")
    try:
        model = model_from_payload(payload)
    except (KeyError, RuntimeError, TypeError) as err:
        raise ValueError(f"{path}: checkpoint weights do not fit its own model description: {err}") from err
    return AECheckpoint(model=model, config=payload["config"], metrics=payload.get("metrics", {}), path=path)
