"""Among walls: the carried hulls beside a wall, and obstacles followed into one, chosen on training-like episodes.

Two pieces of ``aenav.shield`` act only where walls are inferred (``aenav.shield.walls``), so no committed
figure on the paper's maps moves (``../false_walls.md``: no wall is inferred on any of their episodes):

- *warm*: a source beside a wall may start from the carried hulls (``GridHistory.warm_walls``): a wall's cells
  are no untracked feeders, as they are no motion sources. Before, every obstacle beside a wall was tracked from
  scratch, and the wall's cells, occupied in every older frame, let it have come out of the wall at any speed.
- *hidden*: an obstacle that the tracks follow into a wall is carried on in there (``aenav.shield.hidden``), and
  the shield keeps clear of where it can step out wherever it can (``SafetyShield(hidden=)``). ``PLACE_WIDTH``
  (cells): a hidden box whose place grows wider is dropped.

Each row is ``shield:astar`` (the strongest planner among walls before these pieces: ``../with/eval.md``) on
training-like episodes: env seeds 7-10 (one per map kind and speed), ``EPISODES`` each, never the ``walled``
suite's. This chose ``PLACE_WIDTH``; the suite's figures are ``eval.md``.

    python sota_runs/navigation/levers/walls/hidden/choose.py [--jobs 2]   # -> choose.{md,json}
"""

from __future__ import annotations

import sys
from pathlib import Path

import torch

import aenav.shield.hidden as hidden_module

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the walls lever: its scripts' command line
from jobs import EPISODES, SEEDS, choose, shielded, training_like

HERE = Path(__file__).resolve().parent
ROWS = (
    ("neither (the code before)", "shield[hidden=false]:astar", False, hidden_module.PLACE_WIDTH),
    ("warm", "shield[hidden=false]:astar", True, hidden_module.PLACE_WIDTH),
    *((f"warm + hidden, PLACE_WIDTH = {w:g}", "shield:astar", True, w) for w in (1.5, 2.0, 3.0)),
)


def run(row: tuple[str, str, bool, float]) -> dict:
    """One row: ``spec`` with the carried hulls beside walls or not, hidden boxes up to ``width`` cells wide."""
    label, spec, warm, width = row
    torch.set_num_threads(1)
    hidden_module.PLACE_WIDTH = width

    suites = training_like(shielded(spec, warm_walls=warm), SEEDS, EPISODES)
    return {"row": label, "policy": spec, "warm_walls": warm, "place_width": width, "suites": suites}


def main() -> None:
    choose(__doc__, __file__, run, ROWS, "`shield:astar`", HERE)


if __name__ == "__main__":
    main()
