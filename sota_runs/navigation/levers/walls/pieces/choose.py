"""Among walls: a map's short wall pieces taken for walls, chosen on training-like episodes.

The wall rule (``aenav.shield.walls``) takes a still run of four cells for a wall. A wall's pieces between two doors
(or a door and the border) are often shorter, and read as grids they are a file of obstacles that may slide into
both doors, so the doors beside them stay shut in the bound: the robot circles in its room until it runs out of
steps. Where an episode has a run (a map with walls), ``JOINED`` takes a still cell with that many still
8-neighbours (the border counting) for a wall too, grown as the runs are: every piece of three or more has a cell
with two. It acts only where a run is inferred, so no committed figure on the paper's maps moves
(``../false_walls.md``: no run on any of their episodes).

Each row is ``shield:astar`` (the strongest planner among walls before: ``../hidden/shielded/eval.md``) on
training-like episodes: env seeds 7-10 (one per map kind and speed, as ``../hidden/choose.py``), ``EPISODES``
each, never the ``walled`` suite's, with the obstacles that step out of a wall tracked from scratch
(``GridHistory.emerge`` off, as when this was chosen: ``../emerged/`` came after). The suite's figures are
``shielded/eval.md`` and ``bare/eval.md``.

    python sota_runs/navigation/levers/walls/pieces/choose.py [--jobs 2]   # -> choose.{md,json}
"""

from __future__ import annotations

import sys
from pathlib import Path

import torch

import aenav.shield.walls as walls_module

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the walls lever: its scripts' command line
from jobs import EPISODES, SEEDS, choose, shielded, training_like

HERE = Path(__file__).resolve().parent
ROWS = (
    ("runs alone (the code before), JOINED = None", None),
    ("pieces of three or more, JOINED = 2", 2),
    ("pairs too, JOINED = 1", 1),
    ("every still cell, JOINED = 0", 0),
)
POLICY = "shield:astar"


def run(row: tuple[str, int | None]) -> dict:
    """One row: ``shield:astar`` with the wall rule's ``JOINED`` at ``joined``."""
    label, joined = row
    torch.set_num_threads(1)
    walls_module.JOINED = joined
    suites = training_like(shielded(POLICY, emerge=False), SEEDS, EPISODES)
    return {"row": label, "policy": POLICY, "joined": joined, "suites": suites}


def main() -> None:
    choose(__doc__, __file__, run, ROWS, f"`{POLICY}`", HERE)


if __name__ == "__main__":
    main()
