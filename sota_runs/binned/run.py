"""The committed evaluations again with the binned bound (``aenav evaluate --track-bins 8``), where
it can change them: each ``eval.json`` of ``sota_runs/`` that a shield or a space-time planner decides
on moving maps, redone into ``sota_runs/binned/`` under the same path, the other entries kept.

    python sota_runs/binned/run.py [--jobs 2] [EVAL_JSON ...]   # default: every such file, slowest first
    python sota_runs/binned/run.py --land   # with the change of default: each file into place, as run.sh makes it

``levers/shield_bins/`` measured that the bound kept per velocity bin (:mod:`aenav.shield.binned`),
in the shield as in the tracked planners, lifts them at 1 m/s; it is to become the default. The
binned bound takes two lanes of hours to measure on every committed evaluation, so the files land
here first, each written by its own command (the committed one with ``--track-bins 8`` and
``--out`` here), and move into place with the change of default (``--land``: the command less the
flag, into the committed folder, the very command that wrote the committed file; refused unless every
file is done). The reports do not read them.
A stopped run resumes: a file is done once its ``eval.md`` is written; a started one goes on from its
partial file.
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import shlex
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
PATTERNS = ("forecast*/*", "predictive_tracked*/*", "*+shield/moving_*", "*+shield/speed_0.*", "*+shield/speed_1")
"""The entries the bound can change: a tracked planner anywhere (its static suites as well: it counts a
grid as moving until it has seen it stay), a shield where obstacles move (on a static grid the shield
bounds nothing)."""
FLAG = ["--track-bins", "8"]
SLOW = ("navigation/final/forecast/", "dynamic/forecast/", "predictive_tracked")  # first, so the lanes end together


def entries(results: dict) -> list[str]:
    return [f"{policy}/{suite}" for suite, by_policy in results["suites"].items() for policy in by_policy]


def affected() -> list[Path]:
    """Every committed evaluation (not the levers': they keep the bound they were measured with) that a
    pattern matches, the slowest first."""
    files = []
    for path in sorted((ROOT / "sota_runs").rglob("eval.json")):
        rel = path.relative_to(ROOT / "sota_runs")
        if rel.parts[0] == "binned" or "levers" in rel.parts:
            continue
        results = json.loads(path.read_text())
        if "aenav.evaluate" in results.get("command", "") and matched(results):
            files.append(path)
    return sorted(files, key=lambda p: next((i for i, s in enumerate(SLOW) if s in str(p)), len(SLOW)))


def matched(results: dict) -> list[str]:
    return [e for e in entries(results) if any(fnmatch.fnmatch(e, p) for p in PATTERNS)]


def command_for(source: Path, out: Path) -> list[str]:
    """The committed command with the binned bound, into ``out``."""
    args = shlex.split(json.loads(source.read_text())["command"])
    if args[:3] != ["python", "-m", "aenav.evaluate"] or "--track-bins" in args:
        raise SystemExit(f"{source}: not a plain aenav evaluate command: {' '.join(args)}")
    i = args.index("--out")
    return [*args[3:i], "--out", str(out.relative_to(ROOT)), *args[i + 2 :], *FLAG]


def redo(source: Path) -> str:
    out = HERE / source.parent.relative_to(ROOT / "sota_runs")
    args = command_for(source, out)
    if (out / "eval.md").exists():
        return f"done already: {out.relative_to(ROOT)}"
    out.mkdir(parents=True, exist_ok=True)
    if not (out / "eval.partial.json").exists():  # the committed file, as written by the new command
        results = json.loads(source.read_text())
        results["command"] = " ".join(["python -m aenav.evaluate", *args])
        (out / "eval.json").write_text(json.dumps(results, indent=2) + "\n")
    start = time.monotonic()
    log = out / "redo.log"
    with log.open("w") as err:
        code = subprocess.call([sys.executable, "-m", "aenav.evaluate", *args, "--redo", ",".join(PATTERNS)],
                               cwd=ROOT, stdout=subprocess.DEVNULL, stderr=err)  # fmt: skip
    if code:
        return f"FAILED ({code}, see {log.relative_to(ROOT)}): {out.relative_to(ROOT)}"
    log.unlink()
    return f"{time.monotonic() - start:.0f} s: {out.relative_to(ROOT)}"


def land() -> None:
    """Every redone file over the committed one, under the committed command (once the binned bound is the
    default, the same evaluation); nothing is moved unless all are done."""
    from aenav.evaluation.compare import markdown
    from aenav.io import atomic_write_text

    moves = []
    for source in affected():
        out = HERE / source.parent.relative_to(ROOT / "sota_runs")
        if not (out / "eval.md").exists() or (out / "eval.partial.json").exists():
            raise SystemExit(f"not redone yet: {out.relative_to(ROOT)} (run this script without --land)")
        results = json.loads((out / "eval.json").read_text())
        if results["command"] != " ".join(["python -m aenav.evaluate", *command_for(source, out)]):
            raise SystemExit(f"{out.relative_to(ROOT)} was written by another command: {results['command']}")
        moves.append((source, results))
    for source, results in moves:
        results["command"] = json.loads(source.read_text())["command"]
        atomic_write_text(json.dumps(results, indent=2) + "\n", source)
        atomic_write_text(markdown(results, results["command"]), source.parent / "eval.md")
        print(f"landed: {source.parent.relative_to(ROOT)}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--land", action="store_true", help="move every redone file into place (see above)")
    parser.add_argument("files", nargs="*", type=Path)
    args = parser.parse_args()
    if args.land:
        return land()
    files = [f.resolve() for f in args.files] or affected()
    for f in files:
        if not matched(json.loads(f.read_text())):
            raise SystemExit(f"{f}: no entry the binned bound can change")
    with ThreadPoolExecutor(args.jobs) as pool:
        for line in pool.map(redo, files):
            print(line, flush=True)


if __name__ == "__main__":
    main()
