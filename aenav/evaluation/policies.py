"""Policies by spec: a planner's name, a trained ``agent.pt``, optionally shielded and labelled.

The one loader behind ``aenav evaluate``, ``aenav plan``, the figures and the inference benchmark.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from types import EllipsisType

from aenav.planners import BASELINES, PredictivePlanner
from aenav.planners.forecast import ForecastPlanner
from aenav.policy import Policy
from aenav.shield import SafetyShield

DEFAULT_POLICIES = "straight,astar,apf,predictive,shield:straight,shield:astar,shield:apf,shield:predictive,oracle"
"""Every classical planner bare and behind the same shield, and the privileged upper bound."""
SHIELD = "shield:"
SHIELD_ONE_STEP = "shield1:"  # the shield without its lookahead (an ablation)
SHIELD_UNTRACKED = "shield_untracked:"  # the shield of the last three grids alone (an ablation; the older levers')
SHIELD_HULL = "shield_hull:"  # the tracked shield with one hull per source, not per velocity bin (an ablation)
_SHIELDS = {SHIELD: {}, SHIELD_ONE_STEP: {"lookahead": False}, SHIELD_UNTRACKED: {"depth": 3, "carry": False},
            SHIELD_HULL: {"track_bins": None}}  # fmt: skip
FORECAST = "forecast:"  # the tracked planner ranking by a learned forecast (aenav.planners.forecast)


def load_policy(spec: str, *, track_bins: int | EllipsisType | None = ...):
    """``(name, policy)`` for a baseline name or an ``agent.pt`` / run dir (named after its
    folder); ``shield:SPEC`` wraps it in :class:`~aenav.shield.SafetyShield` (named
    ``<name>+shield``; ``shield1:SPEC``, ``<name>+shield1``, without the lookahead;
    ``shield_untracked:SPEC``, ``<name>+shield_untracked``, with the three-grid bound alone;
    ``shield_hull:SPEC``, ``<name>+shield_hull``, with one hull per source: :mod:`aenav.shield.binned`);
    ``forecast:PATH`` is the tracked planner ranking by a trained ``forecast.pt``
    (:class:`~aenav.planners.forecast.ForecastPlanner`); ``LABEL=SPEC`` names it. ``track_bins`` (a
    count, or None for one hull per source: :mod:`aenav.shield.binned`) replaces the default velocity
    bins of every shield and space-time planner the spec builds, so that one evaluation can measure
    either bound under the same names (``aenav evaluate --track-bins``)."""
    bins = {} if track_bins is ... else {"track_bins": track_bins}
    label, sep, rest = spec.partition("=")
    if sep:
        if not label or not rest:
            raise ValueError(f"a named policy is LABEL=SPEC, got {spec!r}")
        return label, load_policy(rest, track_bins=track_bins)[1]
    for prefix, options in _SHIELDS.items():
        if spec.startswith(prefix):
            name, policy = load_policy(spec[len(prefix) :], track_bins=track_bins)
            return f"{name}+{prefix[:-1]}", SafetyShield(policy, **(bins | options))  # (a spec's own bound wins)
    if spec.startswith(FORECAST):
        return "forecast", ForecastPlanner.load(spec[len(FORECAST) :], **bins)
    if spec in BASELINES:
        planner = BASELINES[spec]
        return spec, planner(**bins) if issubclass(planner, PredictivePlanner) else planner()
    if not Path(spec).exists():
        raise FileNotFoundError(
            f"policy {spec!r} is neither a planner ({', '.join(BASELINES)}) nor an agent.pt file or run dir"
        )
    policy = Policy.load(spec)
    return policy.path.parent.name, policy


def add_track_bins(parser: argparse.ArgumentParser) -> None:
    """``--track-bins N|none`` (default: each planner's own), for :func:`load_policy`'s ``track_bins``."""

    def count(value: str) -> int | None:
        if value.lower() == "none":
            return None
        if not value.isdigit() or int(value) < 1:
            raise argparse.ArgumentTypeError(f"a count ≥ 1 or none, got {value!r}")
        return int(value)

    parser.add_argument("--track-bins", default=..., type=count, metavar="N|none",
                        help="velocity bins of every tracked bound (none: one hull)")  # fmt: skip
