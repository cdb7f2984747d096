"""Evaluate policies on named suites: ``python -m aenav.evaluate --policy astar,PATH``.

    python -m aenav.evaluate --episodes 1000        # every classical planner, bare and shielded, and the oracle
    python -m aenav.evaluate --policy oracle,predictive,shield:predictive,shield:astar,astar --suites speeds
    python -m aenav.evaluate --policy outputs/train/<run>/agent.pt --suites static,moving --out eval/

``--policy`` takes planner names (straight, astar, apf, predictive, predictive_risk, predictive_tracked,
predictive_boxed; oracle, which is privileged: handed the true obstacle state, an upper bound, marked so in every
table) and ``agent.pt`` files (or run dirs) of trained policies, comma-separated, each optionally named as
``LABEL=SPEC``;
``shield:SPEC`` puts the safety filter of ``aenav.shield`` around a policy (``shield1:SPEC``: without
its lookahead; ``shield_untracked:SPEC``: with the three-grid bound alone; ``shield_hull:SPEC``: one hull
per source, not per velocity bin); a planner's or shield's name may carry constructor options,
``NAME[KEY=VALUE,...]`` (``shield[lookahead=false]:forecast[carry=false]:DIR``), so that an ablation is one
command. The default compares like
with like: each classical planner bare and behind the same shield.
Suites: ``static`` (the paper's maps), ``moving`` (v_max 0.25, 0.5, 1.0 m/s), ``speeds`` (v_max 0, 0.25, 0.5, 0.75, 1.0
m/s: the dynamic-environment sweep of ``sota_runs/``), ``movingai`` (the four MovingAI maps of
``aenav/evaluation/maps``, copied from the project's shared maps, padded), ``walled`` (generated rooms and mazes
whose obstacles move over the walls at 0.5 and 1 m/s: no training run draws them). Every
policy meets the same episodes. Writes ``eval.json`` and ``eval.md`` to ``--out``. An evaluation
saves its results so far to ``--out``'s ``eval.partial.json`` after each policy's suite; the same
command run again resumes from it (another command is refused until the file is deleted), and the
file is removed once ``eval.json`` is written. ``--redo '*+shield/moving_*'`` starts from ``--out``'s
``eval.json``, written by the same command, and runs again only the ``POLICY/SUITE`` entries that
match (after a change that only they can see); the rest are kept as they are. ``--track-bins 8``
(or ``none``: one hull per source) sets the velocity bins of every shield and space-time planner's
tracked bound (:mod:`aenav.shield.binned`), the names unchanged: the same evaluation under either bound.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import torch

from aenav.evaluation.compare import evaluate, evaluation_settings, markdown, redo
from aenav.evaluation.policies import DEFAULT_POLICIES, add_track_bins, split_policies
from aenav.io import atomic_write_text


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--policy", default=DEFAULT_POLICIES, help="comma-separated planners and/or agent.pt")
    parser.add_argument("--suites", default="static,moving,movingai",
                        help="comma-separated: static, moving, speeds, movingai, walled")  # fmt: skip
    parser.add_argument("--episodes", type=int, default=1000)
    parser.add_argument("--out", default="outputs/eval")
    parser.add_argument("--maps-dir", default=None, help="folder of MovingAI .map files (default: the four shipped)")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--latency-calls", type=int, default=200, help="timed calls per latency figure (one robot)")
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--redo", default=None, metavar="POLICY/SUITE,...",
                        help="run again only these entries of --out's eval.json (fnmatch patterns)")  # fmt: skip
    add_track_bins(parser)
    argv = sys.argv[1:] if argv is None else argv
    args = parser.parse_args(argv)
    for flag, value in (("--episodes", args.episodes), ("--latency-calls", args.latency_calls)):
        if value < 1:
            raise SystemExit(f"{flag} must be ≥ 1, got {value}")
    torch.set_num_threads(args.threads)
    command = " ".join(["python -m aenav.evaluate", *without_redo(argv)])
    out = Path(args.out)
    partial = out / "eval.partial.json"
    out.mkdir(parents=True, exist_ok=True)
    if args.redo is not None and not partial.exists():  # (a stopped --redo resumes from its partial file)
        start_redo(out, command, args)
    if partial.exists():
        print(f"resuming from {partial} (the results it holds are not run again)", file=sys.stderr)
    try:
        results = evaluate(split_policies(args.policy), args.suites.split(","), args.episodes, maps_dir=args.maps_dir,
                           device=args.device, latency_calls=args.latency_calls, partial=partial,
                           track_bins=args.track_bins)  # fmt: skip
    except (FileNotFoundError, ValueError) as err:  # a bad --policy, --suites or --maps-dir: say which, no traceback
        raise SystemExit(f"aenav evaluate: {err}") from err
    results["command"] = command
    text = markdown(results, command)
    atomic_write_text(json.dumps(results, indent=2) + "\n", out / "eval.json")
    atomic_write_text(text, out / "eval.md")
    partial.unlink(missing_ok=True)
    print(text)
    print(f"wrote {out / 'eval.json'} and {out / 'eval.md'}")


def without_redo(argv: list[str]) -> list[str]:
    """The command line less ``--redo``: the command that the redone ``eval.json`` reproduces whole."""
    out, skip = [], False
    for arg in argv:
        if skip:
            skip = False
        elif arg == "--redo":
            skip = True
        elif not arg.startswith("--redo="):
            out.append(arg)
    return out


def start_redo(out: Path, command: str, args: argparse.Namespace) -> None:
    """``--out``'s ``eval.json`` less the ``--redo`` entries, as the partial file to resume from."""
    finished = out / "eval.json"
    if not finished.exists():
        raise SystemExit(f"aenav evaluate: --redo starts from {finished}, which does not exist: run without --redo")
    saved = json.loads(finished.read_text())
    if saved.get("command") != command:
        raise SystemExit(f"aenav evaluate: --redo needs {finished} written by this command ({command!r}), "
                         f"not by {saved.get('command')!r}")  # fmt: skip
    policies, suites = split_policies(args.policy), args.suites.split(",")
    settings = evaluation_settings(policies, suites, args.episodes, maps_dir=args.maps_dir, device=args.device,
                                   latency_calls=args.latency_calls, track_bins=args.track_bins)  # fmt: skip
    try:
        dropped = redo(saved, args.redo.split(","), out / "eval.partial.json", settings)
    except ValueError as err:
        raise SystemExit(f"aenav evaluate: {err}") from err
    print(f"redoing {len(dropped)} entries of {finished}: {', '.join(dropped)}", file=sys.stderr)


if __name__ == "__main__":
    main()
