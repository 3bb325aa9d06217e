"""The shared shape of kfa's argparse command lines (``kfa.data``, ``kfa.grsi``): parse, run the
subcommand, and turn a :class:`~kfa.errors.KfaError` into one line on stderr with exit code 2."""

from __future__ import annotations

import argparse
import os
import sys
from typing import Callable

from kfa.errors import KfaError


def run_cli(build_parser: Callable[[], argparse.ArgumentParser], argv: list[str] | None, prog: str) -> int:
    """Parse ``argv`` with the parser ``build_parser`` makes and call the chosen ``func(args)``."""
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except KfaError as exc:
        print(f"{prog}: error: {exc}".replace("\n", " "), file=sys.stderr)
        return 2
    except BrokenPipeError:  # `... | head` closed the pipe: stop quietly, as Unix tools do
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
