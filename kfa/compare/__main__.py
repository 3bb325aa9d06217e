"""``python -m kfa.compare``: compare run folders and multirun sweeps as one Table-3-shaped table.

    python -m kfa.compare outputs/ablation/default [more run or sweep folders ...] [--out DIR]
        [--baseline GROUP] [--ignore KEY ...] [--strict] [--per-clip]

Prints the table (markdown) with its notes and writes ``compare.md``, ``compare.csv`` and
``compare.png`` into ``--out`` (default: the current directory). Runs are grouped by their resolved
config without the seed and the per-run keys (see :mod:`kfa.compare.collect`). Errors in user input
print one line ``kfa.compare: error: <path or flag>: <problem>`` and exit with status 2, writing
nothing.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from kfa.cli import run_cli
from kfa.compare.collect import PER_RUN_KEYS, collect
from kfa.compare.report import OUTPUTS, markdown, write_report
from kfa.compare.summary import summarize

PROG = "kfa.compare"


def cmd_compare(a: argparse.Namespace) -> int:
    found = collect(a.paths, a.ignore, a.strict)
    summary = summarize(found.groups, a.baseline)
    written = write_report(summary, a.out, found.ignored, a.per_clip)
    sys.stdout.write(markdown(summary, found.ignored, a.per_clip))
    print(f"\nwrote {', '.join(str(p) for p in written)}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog=PROG, description="Compare kfa run folders and multirun sweeps as one "
                                "Table-3-shaped table (README.md: Comparing runs).",
                                epilog=f"Grouping: equal run names and resolved configs without "
                                       f"{', '.join(PER_RUN_KEYS)} (resume: only whether set); a key that only runs "
                                       f"of other kfa commits record does not split a group (see --strict). "
                                       f"Outputs: {', '.join(OUTPUTS)}.")
    p.add_argument("paths", nargs="+", metavar="RUN_OR_SWEEP_DIR",
                   help="run folders (with resolved_config.yaml) or folders holding them, searched recursively")
    p.add_argument("--out", type=Path, default=Path("."), metavar="DIR",
                   help="folder for compare.md, compare.csv, compare.png (default: the current directory)")
    p.add_argument("--baseline", metavar="GROUP", help="add per-row deltas against this group (its label or run name)")
    p.add_argument("--ignore", action="append", default=[], metavar="KEY",
                   help="also leave this dotted config key out of the grouping (repeatable), e.g. algo.path")
    p.add_argument("--per-clip", action="store_true",
                   help="add a table per group of the motion-library clips (runs over a library; aggregates otherwise)")
    p.add_argument("--strict", action="store_true",
                   help="a config key only some runs record separates them even across kfa commits")
    p.set_defaults(func=cmd_compare)
    return p


def main(argv: list[str] | None = None) -> int:
    return run_cli(build_parser, argv, PROG)


if __name__ == "__main__":
    sys.exit(main())
