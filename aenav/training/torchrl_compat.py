"""The one place where aenav reaches into TorchRL's private attributes.

Why: resuming a run exactly needs the episodes in flight, and TorchRL's ``Collector`` keeps them
in a private ``_carrier`` TensorDict (the next observation, step counts, returns) that its public
``state_dict`` leaves out. Written against torchrl 0.14 (``pyproject.toml`` pins 0.14.1); any other
minor version is refused with a message, rather than resuming from a carrier that has moved.
"""

from __future__ import annotations

import torchrl
from tensordict import TensorDictBase

WRITTEN_FOR = "0.14"
"""The torchrl minor version whose private attributes this module reads."""


def check_version(version: str | None = None) -> None:
    """Raise unless ``version`` (default: the installed torchrl) is the minor version this adapter knows."""
    version = torchrl.__version__ if version is None else version
    if version.split("+")[0].split(".")[:2] != WRITTEN_FOR.split("."):
        raise RuntimeError(
            f"aenav.training.torchrl_compat was written for torchrl {WRITTEN_FOR}.x, found torchrl {version}: "
            "check that Collector still keeps its in-flight step in `_carrier`, then update WRITTEN_FOR"
        )


def collector_carrier(collector) -> TensorDictBase:
    """A copy of the collector's in-flight step (what the next batch starts from)."""
    check_version()
    return collector._carrier.clone()


def load_collector_carrier(collector, carrier: TensorDictBase) -> None:
    """Put a saved in-flight step back, after the collector is built (building it resets the env)."""
    check_version()
    collector._carrier.update(carrier.to(collector._carrier.device))
