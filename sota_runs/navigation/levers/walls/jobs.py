"""What the walls levers' scripts share: ``--jobs`` processes, the command as their reports name it, the reports."""

from __future__ import annotations

import argparse
import json
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[4]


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
