"""Among walls: a long run of still cells taken for a wall after 4 grids, not 12, on training-like episodes.

Walls are inferred after ``WALL_AFTER`` (12) grids of an episode (``aenav.shield.walls``): on the paper's maps four
slow obstacles can stand in a line for a while, and fewer grids take them for a wall (``../false_walls.md``).
Until then every door of a map with walls is shut, and an obstacle that walks into a wall is not followed in. Eight
obstacles standing in a line are far rarer than four: ``GridHistory.early_run`` (``aenav.shield.walls.EARLY_RUN``)
takes an episode with a run of that many still cells for a map with walls from ``EARLY_AFTER`` (4) grids on, its
walls then inferred as after 12 (runs of four and the pieces joined to them). The false walls it adds on the paper's
maps are counted by ``../false_walls.py``.

Each row is a shielded planner on training-like episodes: env seeds 7-10 (one per map kind and speed, as
``../pieces/choose.py``), ``EPISODES`` each, never the ``walled`` suite's; ``early_run`` None (walls after 12 grids
alone) or 8, the rest as committed.

    python sota_runs/navigation/levers/walls/early/choose.py [--jobs 2]   # -> choose.{md,json}
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the walls lever: its scripts' command line
from jobs import SHIELDED, choose, shielded_row

HERE = Path(__file__).resolve().parent
ROWS = tuple((f"{name}, early_run {run}", spec, {"early_run": run}) for name, spec in SHIELDED for run in (None, 8))


def main() -> None:
    choose(__doc__, __file__, shielded_row, ROWS, "each row's shielded planner", HERE)


if __name__ == "__main__":
    main()
