"""The one command line of the report generators: write ``<root>/README.md``, or ``--check`` it."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path


def report_main(
    module: str, doc: str | None, root: Path, render: Callable[[Path], str], argv: list[str] | None
) -> None:
    parser = argparse.ArgumentParser(prog=f"python -m {module}", description=doc,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)  # fmt: skip
    parser.add_argument("--root", type=Path, default=root)
    parser.add_argument("--check", action="store_true", help="fail if README.md is not what the runs give")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    if not args.root.is_dir():
        raise SystemExit(f"--root {args.root} is not a folder (the reports read a checkout's sota_runs/: pass "
                         "--root or set AENAV_SOTA_RUNS)")  # fmt: skip
    text, readme = render(args.root), args.root / "README.md"
    if args.check:
        if not readme.is_file() or readme.read_text() != text:
            raise SystemExit(f"{readme} is not what the committed runs give: run python -m {module}")
        print(f"{readme} is up to date")
        return
    readme.write_text(text)
    print(f"wrote {readme}")
