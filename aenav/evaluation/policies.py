"""Policies by spec: a planner's name, a trained ``agent.pt``, optionally shielded and labelled.

The one loader behind ``aenav evaluate``, ``aenav plan``, the figures and the inference benchmark.
"""

from __future__ import annotations

import argparse
import re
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
    (:class:`~aenav.planners.forecast.ForecastPlanner`); ``LABEL=SPEC`` names it. A planner's or a
    shield's name may carry constructor options, ``NAME[KEY=VALUE,...]`` (``predictive_tracked[depth=3]``,
    ``shield[lookahead=false]:astar``, ``forecast[weight=0]:PATH``; values are ints, floats,
    true/false, none or strings), kept in its name, so that an ablation is one evaluation command.
    ``track_bins`` (a count, or None for one hull per source: :mod:`aenav.shield.binned`) replaces the
    default velocity bins of every shield and space-time planner the spec builds, so that one
    evaluation can measure either bound under the same names (``aenav evaluate --track-bins``); a
    spec's own bound wins."""
    bins = {} if track_bins is ... else {"track_bins": track_bins}
    equals, bracket = spec.find("="), spec.find("[")
    if equals >= 0 and (bracket < 0 or equals < bracket):  # (an "=" inside [...] is an option's)
        label, rest = spec[:equals], spec[equals + 1 :]
        if not label or not rest:
            raise ValueError(f"a named policy is LABEL=SPEC, got {spec!r}")
        return label, load_policy(rest, track_bins=track_bins)[1]
    head, options, tail = _split_options(spec)
    shown = f"{head}[{options}]" if options else head
    own = _parse_options(options, spec)  # (what a spec names wins over the prefix's bound, which wins over bins)
    if f"{head}:" in _SHIELDS and tail is not None:
        name, policy = load_policy(tail, track_bins=track_bins)
        return f"{name}+{shown}", _build(SafetyShield, spec, policy, **(bins | _SHIELDS[f"{head}:"] | own))
    if f"{head}:" == FORECAST and tail is not None:
        return shown, _build(ForecastPlanner.load, spec, tail, **(bins | own))
    if head in BASELINES and tail is None:
        planner = BASELINES[head]
        return shown, _build(planner, spec, **((bins if issubclass(planner, PredictivePlanner) else {}) | own))
    if options is not None:
        raise ValueError(f"options apply to a planner or a shield ({', '.join(BASELINES)}; forecast:, "
                         f"{', '.join(_SHIELDS)}), not to {spec!r}")  # fmt: skip
    if not Path(spec).exists():
        raise FileNotFoundError(
            f"policy {spec!r} is neither a planner ({', '.join(BASELINES)}) nor an agent.pt file or run dir"
        )
    policy = Policy.load(spec)
    return policy.path.parent.name, policy


def split_policies(text: str) -> list[str]:
    """``--policy``'s comma-separated specs; a comma inside ``[...]`` separates a spec's options."""
    specs, depth, start = [], 0, 0
    for i, char in enumerate(text):
        depth += (char == "[") - (char == "]")
        if char == "," and depth == 0:
            specs.append(text[start:i])
            start = i + 1
    return [*specs, text[start:]]


_HEAD = re.compile(r"(?P<head>[A-Za-z_]\w*)(?:\[(?P<options>[^\[\]]*)\])?(?::(?P<tail>.+))?")


def _split_options(spec: str) -> tuple[str, str | None, str | None]:
    """``NAME[OPTIONS]:TAIL`` as ``(NAME, OPTIONS, TAIL)`` (None where absent); a spec of another
    shape (a path) is its own head."""
    match = _HEAD.fullmatch(spec)
    if match is None or (match["tail"] is not None and f"{match['head']}:" not in (*_SHIELDS, FORECAST)):
        if "[" in spec:
            raise ValueError(f"policy options are NAME[KEY=VALUE,...] right after a planner's or shield's name, "
                             f"got {spec!r}")  # fmt: skip
        return spec, None, None
    return match["head"], match["options"], match["tail"]


def _parse_options(options: str | None, spec: str) -> dict:
    parsed: dict = {}
    for item in (options or "").split(","):
        if not item.strip():
            continue
        key, sep, value = (part.strip() for part in item.partition("="))
        if not sep or not key.isidentifier():
            raise ValueError(f"an option of {spec!r} is KEY=VALUE, got {item!r}")
        parsed[key] = _literal(value)
    return parsed


def _literal(text: str):
    named = {"true": True, "false": False, "none": None, "null": None}
    if text.lower() in named:
        return named[text.lower()]
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _build(factory, spec: str, *args, **kwargs):
    """``factory(*args, **kwargs)``, an unknown option refused by the spec that named it."""
    try:
        return factory(*args, **kwargs)
    except TypeError as err:
        if "keyword argument" not in str(err):
            raise
        raise ValueError(f"policy {spec!r}: {err}") from err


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
