"""Among walls: an obstacle stepping out of a wall tracked from where its hidden box puts it, on training-like episodes.

An obstacle that comes out of a wall is a new source, and no carried box reaches it (a wall's cells are no motion
sources), so it was tracked from scratch; the wall's cells, occupied in every older frame, then let it have come out
at any speed, and its bound is as wide as untracked for a few grids (``../hidden/anatomy.md``: most collisions left
among walls were such boxed-in steps). Where the obstacle was followed into the wall (``aenav.shield.hidden``), its
box moved a step on says where it is and how fast it goes: ``GridHistory.emerge`` lets a source that such a box
reaches start from it, as from a carried box (``aenav.shield.hidden.hide``'s second result, ``track_binned``'s
``emerged``). Not sound: another obstacle may have been in the wall unseen. It acts only where walls are
inferred, so no committed figure on the paper's maps moves (``../false_walls.md``).

Each row is a shielded planner on training-like episodes: env seeds 7-10 (one per map kind and speed, as
``../pieces/choose.py``), ``EPISODES`` each, never the ``walled`` suite's; ``emerge`` off and on, the rest as
committed. The suite's figures are ``shielded/eval.md`` and ``bare/eval.md``.

    python sota_runs/navigation/levers/walls/emerged/choose.py [--jobs 2]   # -> choose.{md,json}
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the walls lever: its scripts' command line
from jobs import SHIELDED, choose, shielded_row

HERE = Path(__file__).resolve().parent
ROWS = tuple((f"{name}, emerge {'on' if on else 'off'}", spec, {"emerge": on}) for name, spec in SHIELDED
             for on in (False, True))  # fmt: skip


def main() -> None:
    choose(__doc__, __file__, shielded_row, ROWS, "each row's shielded planner", HERE)


if __name__ == "__main__":
    main()
