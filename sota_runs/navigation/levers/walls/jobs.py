"""What the walls levers' scripts share: ``--jobs`` processes, the command as their reports name it, the reports,
and the training-like episodes that their choices are made on."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import torch

from aenav.evaluation.policies import load_policy
from aenav.evaluation.rollout import rollout
from aenav.evaluation.suites import WALLED
from aenav.task import NavConfig, NavTask
from aenav.task.outcomes import OUTCOMES

ROOT = Path(__file__).resolve().parents[4]
SEEDS = (7, 8, 9, 10)
"""Env seeds of the training-like episodes that the walls levers choose on, one per ``walled`` suite (never its own)."""
EPISODES = 200
"""Episodes per training-like seed."""
SHIELDED = (("shielded A*", "shield:astar"), ("shielded predictive_boxed", "shield:predictive_boxed"),
            ("the shielded configuration", "shield:forecast:sota_runs/navigation/final/forecast/seed0"))  # fmt: skip
"""(name, spec) of the shielded planners a walls lever is chosen for: the strongest classical planners and the
configuration, each behind the shield."""


def pool_and_command(doc: str, script: str) -> tuple[ProcessPoolExecutor, str]:
    """The processes of ``--jobs`` (one thread each) for the script at ``script`` (its ``__file__``, ``doc`` its
    module doc), and the command that ran it, from the repository root."""
    parser = argparse.ArgumentParser(description=doc.split("\n\n")[0])
    parser.add_argument("--jobs", type=int, default=1, help="processes (one thread each)")
    jobs = parser.parse_args().jobs
    command = f"python {Path(script).resolve().relative_to(ROOT)}" + (f" --jobs {jobs}" * (jobs > 1))
    return ProcessPoolExecutor(jobs), command


def write(folder: Path, stem: str, record: dict, lines: list[str]) -> None:
    """``stem``.json (``record``) and ``stem``.md (``lines``) in ``folder``."""
    (folder / f"{stem}.json").write_text(json.dumps(record, indent=1))
    (folder / f"{stem}.md").write_text("\n".join(lines) + "\n")
    print(f"wrote {folder / f'{stem}.md'}", file=sys.stderr)


def shielded(spec: str, **history: object) -> Callable[[], object]:
    """A maker of fresh ``spec`` policies (a shielded planner) with ``history``'s attributes (a lever's switches:
    ``warm_walls``, ``emerge``) set on its shield's ``GridHistory`` and on its planner's, where it has one."""

    def make() -> object:
        policy = load_policy(spec)[1]
        for memory in (policy.history, getattr(policy.policy, "history", None)):
            for name, value in history.items():
                if memory is not None:
                    if not hasattr(memory, name):
                        raise AttributeError(f"GridHistory has no {name!r}")
                    setattr(memory, name, value)
        return policy

    return make


def shielded_row(row: tuple[str, str, dict[str, object]]) -> dict:
    """A choosing script's row ``(label, spec, switches)``: :func:`training_like` of the shielded planner ``spec`` with
    ``switches`` (one or more :class:`~aenav.shield.history.GridHistory` attributes) set as :func:`shielded` sets them,
    in one thread (a ``--jobs`` process's); the record names the switches beside the policy."""
    label, spec, switches = row
    torch.set_num_threads(1)
    suites = training_like(shielded(spec, **switches), SEEDS, EPISODES)
    return {"row": label, "policy": spec, **switches, "suites": suites}


def training_like(policy: Callable[[], object], seeds: Sequence[int], episodes: int) -> dict[str, dict[str, float]]:
    """Per ``walled`` suite (map kind and speed, in order), the outcome shares of ``policy()`` (a fresh one per suite)
    on ``episodes`` of env seed ``seeds[i]``: maps like the suite's, never its episodes."""
    out = {}
    for seed, (kind, speed) in zip(seeds, WALLED, strict=True):
        task = NavTask(NavConfig(moving=True, v_max=speed, map_kind=kind), seed=seed)
        outcome = rollout(task, policy(), state=task.reset(episodes)).outcome
        out[f"{kind}_{speed:g}"] = {o: float((outcome == i).float().mean()) for i, o in enumerate(OUTCOMES)}
    return out


def choose(doc: str, script: str, run: Callable[[tuple], dict], rows: Sequence[tuple], who: str, folder: Path) -> None:
    """A choosing script's ``main``: ``run`` each of ``rows`` in the ``--jobs`` processes, and write choose.{md,json}
    in ``folder`` (:func:`choice_lines`, ``who`` the planner the rows run)."""
    pool, command = pool_and_command(doc, script)
    with pool:
        done = list(pool.map(run, rows))
    lines = choice_lines(doc, command, torch.__version__, who, SEEDS, EPISODES, done)
    write(folder, "choose", {"command": command, "torch": torch.__version__, "rows": done}, lines)


def choice_lines(doc: str, command: str, torch_version: str, who: str, seeds: Sequence[int], episodes: int,
                 rows: list[dict]) -> list[str]:  # fmt: skip
    """A choice's report: one line per row (``rows[i]["row"]``, its ``"suites"`` as :func:`training_like` gives);
    ``who`` (Markdown) says which planner the rows run."""
    names = list(rows[0]["suites"])
    lines = [f"# {doc.splitlines()[0]}", "", f"`{command}` (torch {torch_version}): {who}, env seeds "
             f"{', '.join(map(str, seeds))}, {episodes} episodes each; success (collision, timeout).", "",
             "| row | " + " | ".join(names) + " |", "| --- |" + " ---: |" * len(names)]  # fmt: skip
    for r in rows:
        cells = [f"{s['success']:.1%} ({s['collision']:.1%}, {s['truncated']:.1%})" for s in r["suites"].values()]
        lines.append(f"| {r['row']} | " + " | ".join(cells) + " |")
    return lines
