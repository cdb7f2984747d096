"""What the report generators share: seed spreads and reading ``eval.json`` by variant."""

from __future__ import annotations

import statistics


def spread(values: list[float], fmt: str = "{:.1%}") -> str:
    """Mean, and the min–max range over seeds when there are several."""
    if not values:
        return "–"
    mean = fmt.format(statistics.fmean(values))
    return mean if len(values) == 1 else f"{mean} ({fmt.format(min(values))}–{fmt.format(max(values))})"


def variant_of(key: str) -> str:
    """How a policy was evaluated, from its ``eval.json`` key: ``"+shield"`` for ``seed0+shield``
    (``python -m aenav.evaluate --policy shield:PATH``), ``""`` for ``seed0`` (as trained)."""
    return key[key.index("+") :] if "+" in key else ""


def variants(evals: list[dict], suite: str | None = None) -> list[str]:
    """The variants in these ``eval.json`` files (in one suite, or any), as-trained first."""
    return sorted({variant_of(key) for e in evals for name, by_policy in e["suites"].items()
                   if suite is None or name == suite for key in by_policy})  # fmt: skip


def suite_metrics(evals: list[dict], suite: str, variant: str = "") -> list[dict]:
    """One seed's metrics per ``eval.json`` that has the suite and the variant."""
    out = []
    for e in evals:
        found = [m for key, m in e["suites"].get(suite, {}).items() if variant_of(key) == variant]
        out += found[:1]
    return out
