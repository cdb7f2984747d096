"""An honest quality report of a trained autoencoder on its test split.

Reconstruction error means little on its own for sparse grids (predicting "all free"
already scores MSE = density), so it stands next to two trivial predictors; cell
classification is scored at 0.5 and at the best threshold (chosen on training maps,
scored on test maps); and the code is probed for what it keeps: a linear fit of the
obstacle count, and how many code units never fire.
"""

from __future__ import annotations

import json
from pathlib import Path

import torch

from aenav.encoders.autoencoder import StackedAutoencoder
from aenav.encoders.dataset import GridDataset

THRESHOLDS = torch.linspace(0.05, 0.95, 19)
PROBE_MAPS = 20_000
BATCH = 4096


@torch.no_grad()
def _outputs(model: StackedAutoencoder, data: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    codes, recons = [], []
    for start in range(0, len(data), BATCH):
        x = data[start : start + BATCH].float()
        code = model.encode(x)
        codes.append(code)
        recons.append(model.decoder(code))
    return torch.cat(codes), torch.cat(recons)


def _classification(
    recon: torch.Tensor, target: torch.Tensor, threshold: float, scored: torch.Tensor | None = None
) -> dict[str, float]:
    """Micro-averaged precision / recall / IoU of ``recon > threshold``, over ``scored`` cells."""
    predicted = recon > threshold
    keep = scored if scored is not None else torch.ones_like(target)
    tp = float((predicted & target & keep).sum())
    fp = float((predicted & ~target & keep).sum())
    fn = float((~predicted & target & keep).sum())
    return {
        "threshold": float(threshold),
        "precision": tp / (tp + fp) if tp + fp else 0.0,
        "recall": tp / (tp + fn) if tp + fn else 0.0,
        "iou": tp / (tp + fp + fn) if tp + fp + fn else 0.0,
    }


def _r2_linear(train_x, train_y, test_x, test_y) -> float:
    design = torch.cat([train_x, torch.ones(len(train_x), 1)], 1).double()
    coef = torch.linalg.lstsq(design, train_y.double()[:, None], driver="gelsd").solution  # SVD: dead units ok
    predicted = torch.cat([test_x, torch.ones(len(test_x), 1)], 1).double() @ coef
    residual = ((test_y.double() - predicted[:, 0]) ** 2).sum()
    total = ((test_y.double() - test_y.double().mean()) ** 2).sum()
    return float(1 - residual / total)


@torch.no_grad()
def quality_report(model: StackedAutoencoder, data: GridDataset) -> dict:
    model = model.eval()
    test = data.test
    probe = data.train[:PROBE_MAPS]
    test_code, test_recon = _outputs(model, test)
    probe_code, probe_recon = _outputs(model, probe)
    x = test.float()
    density = x.mean(1, keepdim=True)
    best = max((_classification(probe_recon, probe, t) for t in THRESHOLDS.tolist()), key=lambda m: m["iou"])
    active = (test_code > 0).float().mean(0)
    extra = {}
    if data.test_outside is not None:  # egocentric patches: border cells are 1 by rule
        inside = ~data.test_outside
        extra["in_map_cells_only"] = {
            "obstacle_density": float(x[inside].mean()),
            "mse": float(((test_recon - x) ** 2)[inside].mean()),
            "mse_all_zeros": float((x[inside] ** 2).mean()),
            "at_0.5": _classification(test_recon, test, 0.5, inside),
            "at_best": _classification(test_recon, test, best["threshold"], inside),
        }
    return {
        "maps": {"test": len(test), "threshold_probe": len(probe), "cells": int(test.shape[1])},
        "mse": float(((test_recon - x) ** 2).mean()),
        "mse_all_zeros": float((x**2).mean()),
        "mse_own_density": float(((density - x) ** 2).mean()),
        "obstacle_density": float(x.mean()),
        "at_0.5": _classification(test_recon, test, 0.5),
        "at_best": {**_classification(test_recon, test, best["threshold"]), "chosen_on": "training maps"},
        "count_r2_from_code": _r2_linear(probe_code, probe.float().sum(1), test_code, x.sum(1)),
        "code_size": int(test_code.shape[1]),
        "dead_code_units": int((active == 0).sum()),
        "code_unit_active_fraction": [round(float(a), 4) for a in active],
        **extra,
    }


def format_report(report: dict, title: str) -> str:
    half, best = report["at_0.5"], report["at_best"]
    lines = [
        f"# Autoencoder quality: {title}",
        "",
        f"Test split: {report['maps']['test']} grids of {report['maps']['cells']} cells, "
        f"obstacle density {report['obstacle_density']:.4f}.",
        "",
        "| measure | value |",
        "| --- | ---: |",
        f"| test MSE | {report['mse']:.5f} |",
        f"| MSE of predicting all zeros | {report['mse_all_zeros']:.5f} |",
        f"| MSE of predicting each map's own density everywhere | {report['mse_own_density']:.5f} |",
        f"| precision / recall / IoU at 0.5 | {half['precision']:.3f} / {half['recall']:.3f} / {half['iou']:.3f} |",
        f"| best threshold (chosen on training maps) | {best['threshold']:.2f} |",
        f"| precision / recall / IoU at best threshold | {best['precision']:.3f} / {best['recall']:.3f} / "
        f"{best['iou']:.3f} |",
        f"| R² of obstacle count from a linear fit on the code | {report['count_r2_from_code']:.4f} |",
        f"| dead code units (never > 0 on the test split) | {report['dead_code_units']} of {report['code_size']} |",
    ]
    inner = report.get("in_map_cells_only")
    if inner:
        a, b = inner["at_0.5"], inner["at_best"]
        lines += [
            f"| in-map cells only (border cells are occupied by rule): density | {inner['obstacle_density']:.4f} |",
            f"| in-map cells only: MSE / MSE of all zeros | {inner['mse']:.5f} / {inner['mse_all_zeros']:.5f} |",
            f"| in-map cells only: precision / recall / IoU at 0.5 | {a['precision']:.3f} / {a['recall']:.3f} / "
            f"{a['iou']:.3f} |",
            f"| in-map cells only: precision / recall / IoU at best threshold | {b['precision']:.3f} / "
            f"{b['recall']:.3f} / {b['iou']:.3f} |",
        ]
    return "\n".join([*lines, ""])


def write_report(report: dict, out_dir: str | Path, title: str) -> str:
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    text = format_report(report, title)
    (out_dir / "ae_quality.json").write_text(json.dumps(report, indent=2) + "\n")
    (out_dir / "ae_quality.md").write_text(text)
    return text
