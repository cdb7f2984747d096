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


CLASSICAL = ("predictive_boxed", "predictive_tracked", "predictive_risk", "predictive", "astar", "apf", "straight")
"""The non-privileged classical planners (``aenav.planners.BASELINES``), strongest expected first."""
ORACLE = "oracle"
BASELINE_ORDER = (*(name + variant for variant in ("", "+shield") for name in CLASSICAL), ORACLE)
"""Every classical planner bare, then behind the same shield, then the privileged oracle."""
LABELS = {"predictive_boxed": "predictive, tracked, boxed", "predictive_tracked": "predictive, tracked",
          "predictive_risk": "predictive, risk-aware",
          "predictive": "predictive (space-time)",
          "astar": "replanning A*", "apf": "potential field", "straight": "straight line",
          "oracle": "oracle"}  # fmt: skip


def load_evals(folder) -> dict:
    """Every ``eval.json`` under ``folder`` (one per planner: ``sota_runs/baselines/run.sh``) merged
    into one: ``{"suites": {suite: {policy: metrics}}, "latency": {...}, "privileged": [...]}``."""
    import json
    from pathlib import Path

    merged: dict = {"suites": {}, "latency": {}, "privileged": [], "commands": []}
    for path in sorted(Path(folder).glob("*/eval.json")) if Path(folder).is_dir() else []:
        part = json.loads(path.read_text())
        for suite, by_policy in part.get("suites", {}).items():
            merged["suites"].setdefault(suite, {}).update(by_policy)
        merged["latency"].update(part.get("latency", {}))
        merged["privileged"] += part.get("privileged", [])
        if "command" in part:
            merged["commands"].append(part["command"])
    return merged


def shown(name: str, privileged: list[str] | set[str] = ()) -> str:
    """A baseline's label in a table: ``replanning A* + shield``; the oracle marked privileged."""
    base, _, variant = name.partition("+")
    label = LABELS.get(base, base) + (" + shield" if variant == "shield" else f" + {variant}" if variant else "")
    return f"{label} *(privileged)*" if name in privileged or base == ORACLE else label


def best_classical(baselines: dict, suite: str, variant: str = "") -> tuple[str, float] | None:
    """The strongest non-privileged classical planner on ``suite`` given the same help
    (``variant`` ``""``: bare, ``"+shield"``: behind the same shield): ``(name, success)``."""
    found = [(name + variant, m["success"]) for name in CLASSICAL
             if (m := baselines.get("suites", {}).get(suite, {}).get(name + variant)) is not None]  # fmt: skip
    return max(found, key=lambda item: item[1]) if found else None


def oracle_success(baselines: dict, suite: str) -> float | None:
    m = baselines.get("suites", {}).get(suite, {}).get(ORACLE)
    return None if m is None else m["success"]
