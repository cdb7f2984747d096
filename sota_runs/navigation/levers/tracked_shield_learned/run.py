"""Before the shield that every contender gets is switched (``levers/track_radius/``): does the tracked,
carried shield at the planner's radius (``SafetyShield(depth=8, carry=True, track_radius=9)``) help or
hinder the learned networks behind it, as it is level with the tracked planner alone? The two networks
for moving maps, seed 0 of each: ``predictive_td3`` (``final/predictive_frame``) and ``route_td3_moving``
(``final/route_moving``), behind the committed shield and behind the tracked one.

    python sota_runs/navigation/levers/tracked_shield_learned/run.py [--jobs 2]   # -> eval.{md,json} here

Tuned on training-like episodes: env seeds 7 and 8, never the evaluation suites' seeds nor the MovingAI
maps; one thread per row, ``--jobs`` rows at a time.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import torch

from aenav.policy import Policy
from aenav.shield import SafetyShield

SPEEDS = (0.5, 1.0)
NETWORKS = {"predictive_td3": "sota_runs/navigation/final/predictive_frame/seed0/agent.pt",
            "route_td3_moving": "sota_runs/navigation/final/route_moving/seed0/agent.pt"}  # fmt: skip
SHIELDS = ("committed", "tracked")
sys.path.insert(0, str(Path(__file__).parents[1]))  # the levers' folder: the risk lever's episodes and rates
from predictive_risk.run import EPISODES, parse_jobs, run_side_by_side, timed_row, timed_table, write_lever  # noqa: E402


def run_row(network: str, shield: str, speed: float) -> dict:
    """One row, in a worker of its own (one thread)."""
    torch.set_num_threads(1)
    policy = Policy.load(NETWORKS[network])
    if shield == "committed":
        return timed_row(network, policy, True, speed)
    tracked = SafetyShield(policy, depth=8, carry=True, track_radius=9, track_steps=None, track_bins=None)
    return timed_row(f"{network}+shield(depth=8, carry, track_radius=9)", tracked, False, speed)


def main() -> None:
    jobs = parse_jobs(__doc__)
    out = Path(__file__).parent
    command = "python sota_runs/navigation/levers/tracked_shield_learned/run.py"
    order = [(network, shield, speed) for speed in SPEEDS for network in NETWORKS for shield in SHIELDS]
    started, rows = time.time(), []
    note = f"Networks: {', '.join(f'`{p}`' for p in NETWORKS.values())}; {jobs} row(s) at a time. "
    shield = "the rows named `+shield` have the committed shield (three grids), the others the one their name gives"

    def each(key: tuple, row: dict) -> None:
        rows.append(row)
        result = {"command": command, "episodes": EPISODES, "networks": NETWORKS, "rows": rows}
        table = timed_table(command, time.time() - started, rows, note, shield=shield)
        write_lever(out, "The tracked shield around the learned networks", result, table)

    run_side_by_side(run_row, order, jobs, each)
    print(f"wrote {out / 'eval.md'}", file=sys.stderr)


if __name__ == "__main__":
    main()
