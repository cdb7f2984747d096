"""What the collisions among walls are: by the shield's check that let the fatal step through, and by the obstacle.

For shielded A* before the pieces of ``choose.py`` (``shield[hidden=false]:astar``, no carried hulls beside walls)
and with them (``shield:astar``), and for the shielded configuration with them, on the ``walled`` suite's first
``EPISODES`` episodes: each collision's fatal step by the strictest check of ``SafetyShield`` that passed it (the
sound ones: clear of the hidden obstacles and with the lookahead; the lookahead; then, where no heading passes, the
bound alone, the plain grid), and its obstacle (the nearest to the robot) by whether it was in a wall a step before
and whether any earlier grid showed it outside the walls.

    python sota_runs/navigation/levers/walls/hidden/anatomy.py [--jobs 2]   # -> anatomy.{md,json}
"""

from __future__ import annotations

import collections
import sys
from pathlib import Path

import torch

from aenav.evaluation.policies import load_policy
from aenav.evaluation.suites import make_suites

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the walls lever: its scripts' command line
from jobs import pool_and_command, write

HERE = Path(__file__).resolve().parent
EPISODES = 200
F = "sota_runs/navigation/final/forecast/seed0"
ROWS = (("shielded A*, before", "shield[hidden=false]:astar", False), ("shielded A*", "shield:astar", True),
        ("the shielded configuration", f"shield:forecast:{F}", True))  # fmt: skip


def run(row: tuple[str, str, bool]) -> list[dict]:
    """Per suite of ``walled``: successes and each collision's (check, out of a wall, seen before) for one row."""
    label, spec, warm = row
    torch.set_num_threads(1)
    out = []
    for suite in make_suites(["walled"]):
        task, cfg = suite.task, suite.task.config
        state = task.reset(EPISODES)
        walls = state.walls > 0.5
        policy = load_policy(spec)[1]
        policy.reset(EPISODES)
        policy.history.warm_walls = warm
        if hasattr(policy.policy, "history"):
            policy.policy.history.warm_walls = warm
        cells = [_cells(state.obstacles, cfg)]
        done = torch.zeros(EPISODES, dtype=torch.bool)
        fatal, success = collections.Counter(), 0
        for _ in range(cfg.max_steps):
            heading = policy.act(state.grid, state.position, state.target)
            level, checks = policy.level.clone(), list(policy.checks)
            state, result = task.step(state, heading)
            cells.append(_cells(state.obstacles, cfg))
            for b in (result.collision & ~done).nonzero().squeeze(1).tolist():
                active = state.active[b]
                k = torch.linalg.vector_norm(state.obstacles[b][active] - state.position[b], dim=-1).argmin()
                track = torch.stack([c[b][active][k] for c in cells])  # [t + 1, 2]: (column, row) per grid
                in_wall = walls[b, track[:, 1], track[:, 0]]
                check = checks[int(level[b])] if int(level[b]) < len(checks) else "none"
                fatal[(check, bool(in_wall[-2]), bool((~in_wall[:-1]).any()))] += 1
            success += int((result.success & ~done).sum())
            done |= result.terminated | result.truncated
            if done.all():
                break
        out.append({"row": label, "policy": spec, "suite": suite.name, "episodes": EPISODES, "success": success,
                    "collisions": [{"check": c, "out_of_a_wall": w, "seen_before": s, "count": n}
                                   for (c, w, s), n in sorted(fatal.items())]})  # fmt: skip
    return out


def _cells(obstacles: torch.Tensor, cfg) -> torch.Tensor:
    return (obstacles / cfg.cell_size).floor().long().clamp(0, cfg.grid_size - 1)


def main() -> None:
    pool, command = pool_and_command(__doc__, __file__)
    with pool:
        rows = [r for rows in pool.map(run, ROWS) for r in rows]
    lines = [f"# {__doc__.splitlines()[0]}", "", f"`{command}` (torch {torch.__version__}): the `walled` suite's "
             f"first {EPISODES} episodes each. Collisions by the check that passed the fatal step; *in a wall*: the "
             "obstacle was in a wall a step before; *seen*: some earlier grid showed it outside the walls.", "",
             "| policy | suite | success | collisions | by check: in a wall and seen / in a wall, never seen / "
             "out of the walls |", "| --- | --- | ---: | ---: | --- |"]  # fmt: skip
    for r in rows:
        by = collections.defaultdict(lambda: [0, 0, 0])
        for c in r["collisions"]:
            slot = 2 if not c["out_of_a_wall"] else 0 if c["seen_before"] else 1
            by[c["check"]][slot] += c["count"]
        total = sum(c["count"] for c in r["collisions"])
        detail = "; ".join(f"{check}: {a} / {b} / {c}" for check, (a, b, c) in by.items())
        lines.append(f"| {r['row']} (`{r['policy']}`) | {r['suite']} | {r['success'] / r['episodes']:.1%} | {total} "
                     f"| {detail} |")  # fmt: skip
    write(HERE, "anatomy", {"command": command, "torch": torch.__version__, "rows": rows}, lines)


if __name__ == "__main__":
    main()
