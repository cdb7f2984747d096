"""Where aenav finds what the repository commits: ``sota_runs/`` (the paper's autoencoders, the
trained planners, the benchmark and report folders).

In a checkout (``python train.py``, an editable install) it is the ``sota_runs/`` beside the
package. An installed wheel carries none of it: set ``AENAV_SOTA_RUNS`` to the ``sota_runs/`` of a
clone of the repository, or name the file itself (``ae.checkpoint=PATH``, ``--policy PATH``).
"""

from __future__ import annotations

import os
from pathlib import Path

ENV_VAR = "AENAV_SOTA_RUNS"
CHECKOUT = Path(__file__).resolve().parents[1] / "sota_runs"


def sota_runs() -> Path | None:
    """``$AENAV_SOTA_RUNS`` if set, else the checkout's ``sota_runs/``, else ``None`` (an installed wheel)."""
    named = os.environ.get(ENV_VAR)
    if named:
        return Path(named).expanduser()
    return CHECKOUT if CHECKOUT.is_dir() else None


def where() -> str:
    """Where committed artefacts are looked for, in words (for error messages)."""
    root = sota_runs()
    if root is None:
        return f"no sota_runs/ folder (an installed package has none: set {ENV_VAR} to a clone's sota_runs/)"
    if not root.is_dir():
        return f"{ENV_VAR}={root}, which is not a folder (it should name a clone's sota_runs/)"
    return f"{root} (set {ENV_VAR} to look elsewhere)"


def committed(relative: str, *, what: str, make: str) -> Path:
    """The committed file ``sota_runs/<relative>``, or a ``FileNotFoundError`` that says where it
    was looked for and how to make it (``make``)."""
    root = sota_runs()
    path = None if root is None else root / relative
    if path is None or not path.exists():
        raise FileNotFoundError(f"{what} (sota_runs/{relative}) not found: looked in {where()}; or make it: {make}")
    return path


def output_dir(relative: str) -> Path:
    """A default output folder ``sota_runs/<relative>``: in the checkout, else under the working directory."""
    root = sota_runs()
    return (root if root is not None else Path.cwd() / "sota_runs") / relative
