"""Where the tracked shield turns the tracked planner's steps, and what that costs: per shield (its
track radius, with and without its lookahead) the steps it turned, how many of them the planner's own
bound holds safe for the step, and per episode, where it turned at least one, the outcome beside the
planner's alone on the same episode (episodes where it turned none are the same step for step).

    python sota_runs/navigation/levers/track_radius/interventions.py   # -> track_radius/interventions.{md,json}

Env seed 8 (training-like, not an evaluation suite), 1000 episodes at 0.5 m/s, one thread.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import torch

from aenav.evaluation.rollout import rollout
from aenav.planners import TrackedPlanner
from aenav.shield import SafetyShield
from aenav.task import NavConfig, NavTask

SEED, SPEED, EPISODES = 8, 0.5, 1000
SHIELDS = ((None, True), (9, True), (None, False), (9, False))
"""(track_radius, lookahead): None is the radius the shield's own check needs (6 cells at 40×40)."""


class Counted(SafetyShield):
    """The shield that counts its turns per episode (rows followed through ``keep``)."""

    def reset(self, batch_size: int | None = None) -> None:
        super().reset(batch_size)
        self.rows = torch.arange(EPISODES)
        self.turned_in = torch.zeros(EPISODES, dtype=torch.long)
        self.turned = self.own_safe = 0

    @torch.no_grad()
    def act(self, grid: torch.Tensor, position: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        wanted = self.policy.act(grid, position, target)
        heading = self.filter(wanted, grid, position)
        turned = (heading != wanted).nonzero().squeeze(1)
        if turned.numel():
            self.turned_in[self.rows[turned]] += 1
            task = self._task(grid.shape[-1])
            _, out, hit = task.move_robot(position[turned].float(), wanted[turned], self.policy.searched[0][turned])
            self.turned += turned.numel()
            self.own_safe += int((~out & ~hit).sum())
        return heading

    @property
    def keep(self):
        inner = super().keep

        def keep(mask: torch.Tensor) -> None:
            self.rows = self.rows[mask]
            inner(mask)

        return keep


def main() -> None:
    torch.set_num_threads(1)
    out, started = Path(__file__).parent, time.time()

    def episodes(policy):
        return rollout(
            NavTask(NavConfig(moving=True, v_max=SPEED), seed=SEED), policy, EPISODES, record_obstacles=False
        )

    alone = episodes(TrackedPlanner(track_bins=None)).outcome == 0
    rows = [{"shield": "none", "success": round(alone.float().mean().item(), 4)}]
    for radius, lookahead in SHIELDS:
        shield = Counted(TrackedPlanner(track_bins=None), depth=8, carry=True, track_radius=radius, track_steps=None,
                         lookahead=lookahead)
        success = episodes(shield).outcome == 0
        hit = shield.turned_in > 0
        rows.append({"shield": f"depth=8, carry, track_radius={radius or 6}" + ("" if lookahead else ", no lookahead"),
                     "success": round(success.float().mean().item(), 4), "turned": shield.turned,
                     "turned_own_safe": shield.own_safe, "episodes_turned": int(hit.sum()),
                     "alone_ok_there": int(alone[hit].sum()), "shielded_ok_there": int(success[hit].sum()),
                     "same_elsewhere": bool((success[~hit] == alone[~hit]).all())})  # fmt: skip
        print(rows[-1], flush=True)
    command = "python sota_runs/navigation/levers/track_radius/interventions.py"
    (out / "interventions.json").write_text(json.dumps({"command": command, "seed": SEED, "speed": SPEED,
                                                        "episodes": EPISODES, "rows": rows}, indent=1))  # fmt: skip
    lines = [
        "# Where the tracked shield turns the tracked planner's steps",
        "",
        f"`{command}` (torch {torch.__version__}, one thread, {time.time() - started:.0f} s on a shared machine). "
        f"`predictive_tracked` (carried) on env seed {SEED}, {EPISODES} episodes at {SPEED:g} m/s, alone and behind "
        "each shield. *Turned*: the steps the shield changed; *own bound safe*: of those, the ones the planner's "
        "own bound held safe for the step; then the episodes with a turn, and how many of them succeed alone and "
        "behind the shield (the others are the same step for step where *same elsewhere* says so).",
        "",
        "| shield | success (%) | turned | own bound safe | episodes turned | succeed alone | succeed shielded "
        "| same elsewhere |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | --- |",
        f"| none | {100 * rows[0]['success']:.1f} | | | | | | |",
        *(
            f"| {r['shield']} | {100 * r['success']:.1f} | {r['turned']} | {r['turned_own_safe']} | "
            f"{r['episodes_turned']} | {r['alone_ok_there']} | {r['shielded_ok_there']} | "
            f"{'yes' if r['same_elsewhere'] else 'no'} |"
            for r in rows[1:]
        ),
    ]
    (out / "interventions.md").write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
