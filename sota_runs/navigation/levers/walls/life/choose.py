"""Among walls: how long a hidden box is kept, on training-like episodes.

A hidden box (``aenav.shield.hidden``) is kept while some hypothesis of it may still be in the wall. One whose
velocity allows an obstacle all but still there stays consistent with every grid, for as long as the episode
lasts, and the cells where it can step out stay in the tracked planners' bound: a door beside it is shut to the
space-time search long after its obstacle came out elsewhere (scratch traces of timeouts on training-like rooms:
the robot pacing before such a door until the episode ran out of steps). ``GridHistory.hidden_life`` drops a box once it has been
moved on that many grids since it went in (``aenav.shield.hidden.LIFE``; None: never). Not sound: a slow obstacle may
still be in the wall. The other row per planner keeps the boxes but lets the planner's search ignore them
(``[hidden=false]``; the shield still keeps clear of them where it can). It acts only where walls are inferred, so
no committed figure on the paper's maps moves (``../false_walls.md``).

Each row is a shielded planner on training-like episodes: env seeds 7-10 (one per map kind and speed, as
``../pieces/choose.py``), ``EPISODES`` each, never the ``walled`` suite's; the rest as committed.

    python sota_runs/navigation/levers/walls/life/choose.py [--jobs 2]   # -> choose.{md,json}
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the walls lever: its scripts' command line
from jobs import choose, shielded_row

HERE = Path(__file__).resolve().parent
FORECAST = "sota_runs/navigation/final/forecast/seed0"
PLANNERS = (("shielded A*", "shield:astar", None),
            ("shielded predictive_boxed", "shield:predictive_boxed", "shield:predictive_boxed[hidden=false]"),
            ("the shielded configuration", f"shield:forecast:{FORECAST}",
             f"shield:forecast[hidden=false]:{FORECAST}"))  # fmt: skip
LIVES = (None, 5, 10, 20)
ROWS = tuple(
    [(f"{name}, hidden_life {life}", spec, {"hidden_life": life}) for name, spec, _ in PLANNERS for life in LIVES]
    + [
        (f"{name}, its search ignores the hidden boxes", bare, {"hidden_life": None})
        for name, _, bare in PLANNERS
        if bare
    ]
)


def main() -> None:
    choose(__doc__, __file__, shielded_row, ROWS, "each row's shielded planner", HERE)


if __name__ == "__main__":
    main()
