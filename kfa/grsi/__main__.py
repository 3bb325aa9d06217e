"""``python -m kfa.grsi``: generate, inspect and plot GRSI fallen-state files. See docs/grsi.md.

    python -m kfa.grsi generate --num-states 1024 --seed 0 --out grsi_1024.npz [--<parameter> VALUE ...]
    python -m kfa.grsi info grsi_1024.npz [--json]
    python -m kfa.grsi plot grsi_1024.npz --out sheet.png [--num 36]

Every generation parameter of :class:`kfa.grsi.GrsiParams` is a flag (``timeout`` → ``--timeout``,
booleans as ``--recombine/--no-recombine``). Errors in user input print one line
``kfa.grsi: error: <file or flag>: <problem>`` and exit with status 2.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from importlib import resources

from kfa.cli import run_cli
from kfa.errors import KfaError
from kfa.grsi.cache import cache_path
from kfa.grsi.generate import generate_file
from kfa.grsi.info import format_settle_report, format_summary, settle_report, summarize
from kfa.grsi.params import GrsiParams
from kfa.grsi.plot import RenderUnavailable, contact_sheet
from kfa.grsi.store import load_states
from kfa.robot import default_robot

PROG = "kfa.grsi"
PLOT_MIN, PLOT_MAX = 16, 64
DOC = resources.files("kfa") / "docs" / "grsi.md"  # packaged copy of docs/grsi.md


class CliError(KfaError):
    """A bad command-line value."""


def _robot(name: str):
    return default_robot(name)


def _add_params(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group(f"generation parameters (kfa.grsi.GrsiParams; {DOC})")
    for f in dataclasses.fields(GrsiParams):
        flag = "--" + f.name.replace("_", "-")
        text = f"{f.metadata['help']} (default {f.default})"
        if isinstance(f.default, bool):
            g.add_argument(flag, dest=f.name, action=argparse.BooleanOptionalAction, default=None, help=text)
        else:
            g.add_argument(flag, dest=f.name, type=type(f.default), default=None, metavar=f.name.upper(), help=text)


def params_from_args(a: argparse.Namespace) -> GrsiParams:
    """GrsiParams with the flags given on the command line; impossible values are CliErrors."""
    given = {f.name: getattr(a, f.name) for f in dataclasses.fields(GrsiParams) if getattr(a, f.name) is not None}
    p = GrsiParams(**given)
    try:
        p.check()
    except ValueError as exc:
        name, problem = str(exc).split(": ", 1)
        raise CliError(f"--{name.replace('_', '-')}: {problem}") from None
    return p


def cmd_generate(a: argparse.Namespace) -> int:
    params = params_from_args(a)
    robot = _robot(a.robot)
    out = a.out or cache_path(robot, params)
    t = time.perf_counter()
    res = generate_file(robot, params, out, progress=not a.quiet)
    c = res.counts
    print(f"{out}: {params.num_states} states ({c['drops_kept']} drops, {c['recombined_kept']} recombined) in "
          f"{time.perf_counter() - t:.1f} s, {res.physics_steps} physics steps")
    print("\n".join(format_settle_report(settle_report(c))))
    return 0


def cmd_info(a: argparse.Namespace) -> int:
    robot = _robot(a.robot)
    for i, f in enumerate(a.files):
        s = summarize(load_states(f, robot), robot)
        print(json.dumps(s) if a.json else ("\n" if i else "") + format_summary(s))
    return 0


def cmd_plot(a: argparse.Namespace) -> int:
    if not PLOT_MIN <= a.num <= PLOT_MAX:
        raise CliError(f"--num: expected {PLOT_MIN} to {PLOT_MAX} poses, got {a.num}")
    robot = _robot(a.robot)
    states = load_states(a.file, robot)
    try:
        n = contact_sheet(states, robot, a.out, num=a.num, seed=a.seed)
    except RenderUnavailable as exc:
        print(f"{PROG}: warning: no OpenGL rendering available, {a.out} not written: {exc}", file=sys.stderr)
        return 0
    print(f"{a.out}: contact sheet of {n} of {states.num_states} states")
    return 0


def build_parser() -> argparse.ArgumentParser:
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--robot", default="g1_29dof", help="robot config conf/robot/<name>.yaml (default g1_29dof)")
    p = argparse.ArgumentParser(prog=PROG, description=f"Gravity-based fallen initial states.\nReference: {DOC}",
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    s = sub.add_parser("generate", parents=[common], help="drop, settle and recombine → a state file (.npz)")
    s.add_argument("--out", metavar="FILE.npz", help="output file (default: the cache; see the reference named by kfa.grsi --help)")
    s.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    _add_params(s)
    s.set_defaults(func=cmd_generate)

    s = sub.add_parser("info", parents=[common], help="distribution: torso height, posture, speeds, sources")
    s.add_argument("files", nargs="+", metavar="FILE")
    s.add_argument("--json", action="store_true", help="one JSON object per file")
    s.set_defaults(func=cmd_info)

    s = sub.add_parser("plot", parents=[common], help="contact sheet of rendered poses (PNG)")
    s.add_argument("file", metavar="FILE")
    s.add_argument("--out", required=True, metavar="SHEET.png")
    s.add_argument("--num", type=int, default=36, help=f"poses, {PLOT_MIN} to {PLOT_MAX} (default 36)")
    s.add_argument("--seed", type=int, default=0, help="which poses (uniform draw; default 0)")
    s.set_defaults(func=cmd_plot)
    return p


def main(argv: list[str] | None = None) -> int:
    return run_cli(build_parser, argv, PROG)


if __name__ == "__main__":
    sys.exit(main())
