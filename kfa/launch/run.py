"""``python -m kfa.run +experiment=<name> [overrides]``: kfa's Hydra app (train, then evaluate). Importing it
registers kfa's schema, resolvers and config sources."""

from __future__ import annotations

import difflib
import os
import re
import sys
from pathlib import Path

import hydra
from hydra import initialize_config_module
from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig

from kfa.errors import KfaError
from kfa.launch import sweep
from kfa.launch.compose_errors import check_composition
from kfa.launch.config_files import register_config_sources, warn_search_path_problems
from kfa.launch.resolvers import register_resolvers
from kfa.launch.run_dirs import record_for_job, remove_created
from kfa.launch.schema import register_schema, validate_config
from kfa.launch.sweep_job import run_job

register_schema()
register_resolvers()
register_config_sources()


@hydra.main(version_base="1.3", config_path="pkg://kfa.conf", config_name="config")
def main(cfg: DictConfig) -> None:
    hc = HydraConfig.get()
    run_dir = Path(hc.runtime.output_dir)
    budget = f"compute={hc.runtime.choices.get('compute', 'custom')}"
    progress = sys.stderr.isatty() or os.environ.get("KFA_PROGRESS") == "1"
    if hc.mode == RunMode.MULTIRUN:  # a sweep job: isolated, recorded in its folder, resumable (kfa.launch.sweep_job)
        return run_job(cfg, run_dir, Path(str(hc.sweep.dir)), int(hc.job.num), list(hc.overrides.task),
                       lambda c: _checked_then_run(c, run_dir, progress, budget))
    try:
        _checked_then_run(cfg, run_dir, progress, budget)
    except KfaError as exc:
        if not (run_dir / "resolved_config.yaml").is_file():  # bad input: nothing of this run is kept
            remove_created(run_dir, record_for_job(run_dir, hc))
        else:  # the run had started (e.g. a plugin failed mid-training): keep its checkpoints and logs
            print(f"kfa: the run folder {run_dir} keeps what was written before the error", file=sys.stderr)
        if os.environ.get("HYDRA_FULL_ERROR") == "1":  # the traceback instead of the line (exit status 1)
            raise
        print(f"kfa: error: {exc}", file=sys.stderr)
        sys.exit(2)


def _checked_then_run(cfg: DictConfig, run_dir: Path, progress: bool, budget: str) -> dict:
    """Validate (bad input: one line before torch and rsl-rl are even imported), then run."""
    spec = validate_config(cfg)
    from kfa.launch.app import run_experiment  # torch and rsl-rl: not for --help or bad input

    return run_experiment(spec, run_dir, progress=progress, budget=budget)


def check_experiments(argv: list[str]) -> None:
    """Unknown ``experiment=`` names end with one line listing the known ones (Hydra's own
    message spans several lines). Sweep functions (``choice(...)``, ``glob(...)``) are left to Hydra."""
    names = []
    for arg in argv:
        m = re.fullmatch(r"\+{0,2}experiment=(.+)", arg)
        if m and "(" not in m.group(1):
            names += [n.strip() for n in m.group(1).split(",") if n.strip()]
    if not names:
        return
    with initialize_config_module(version_base="1.3", config_module="kfa.conf"):
        known = sorted(GlobalHydra.instance().hydra.config_loader.get_group_options("experiment"))
    for name in names:
        if name not in known:
            close = difflib.get_close_matches(name, known, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            print(f"kfa: error: experiment={name}: no config experiment/{name}.yaml on the search path; "
                  f"known: {known}{hint}", file=sys.stderr)
            sys.exit(2)


def cli() -> None:
    """``python -m kfa.run``: check the command line (one line, exit 2, on bad input), then run or sweep."""
    warn_search_path_problems()
    check_experiments(sys.argv[1:])
    argv, dry = sweep.take_dry_run(sys.argv[1:])
    single = check_composition(argv)  # bad overrides: one line, exit 2, no run folder

    # -m: every job is checked before the first one runs (bad input: one line per bad job, exit 2);
    # +dry_run=true stops after the checks; hydra.sweep.dir is pinned so that a re-run continues the sweep
    sys.argv = [sys.argv[0], *(argv if single and not dry else sweep.preflight(sys.argv[1:]))]
    try:
        main()
    except KeyboardInterrupt:
        sys.exit(sweep.report(interrupted=True))
    sys.exit(sweep.report())
