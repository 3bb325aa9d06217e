"""Sweeps that survive their jobs: the parent side of ``python -m kfa.run -m ...``.

1. Pre-flight (:func:`preflight`, called by ``kfa.run`` before Hydra's own main): the sweep is
   expanded with Hydra's basic sweeper (``hydra.sweeper.params`` and the command line, cartesian
   product, the same job numbers), every job's config is composed as the launcher composes it
   (``load_sweep_config``) and checked as a run checks itself (``kfa.launch.app.setup``: schema and
   plugin parameters, motion and policy files, resume targets, devices, the one-environment
   probe). Bad input: one line per bad job (``kfa: error: job <n> (<override>): <error>``), exit
   status 2, nothing runs and nothing is written. ``+dry_run=true`` prints the job list and the
   result of the checks, and runs nothing.
2. Each job runs isolated (:mod:`kfa.launch.sweep_job`): a failure writes ``error.txt`` and
   ``status.json`` into its folder and the other jobs run; at the end :func:`report` prints jobs
   done, failed and skipped, each failed job's folder and reason, and the exit status is 1 if a
   job failed.
3. Resume: the sweep root holds ``sweep.json`` (the jobs: number, overrides, folder; one entry
   per run of the command in ``invocations``). The same command with the same ``hydra.sweep.dir``
   continues the sweep (jobs with ``metrics.json`` are skipped, interrupted ones continue from
   their last checkpoint, failed ones run again); a different sweep in that folder is refused
   with one line. Without ``hydra.sweep.dir`` on the command line, kfa pins the dated default to
   the command (``hydra.sweep.dir=multirun/<date>``) so that every job and the summary agree on it.
"""

from __future__ import annotations

import copy
import os
import re
import socket
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
from hydra._internal.utils import get_args_parser
from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig
from hydra.core.override_parser.overrides_parser import OverridesParser
from hydra.types import RunMode
from omegaconf import OmegaConf, open_dict, read_write

from kfa.errors import KfaError
from kfa.files import write_json
from kfa.launch.compose_errors import CONFIG_NAME, explain, make_hydra
from kfa.launch.resolvers import register_resolvers
from kfa.launch.schema import register_schema, validate_config
from kfa.launch.sweep_job import STATUS, SWEEP, JobState, job_state, now_iso, one_line, read_json

BASIC_SWEEPER = "hydra._internal.core_plugins.basic_sweeper.BasicSweeper"


@dataclass
class PlannedJob:
    num: int
    overrides: list[str]  # the job's task overrides, as the launcher passes them
    swept: list[str]  # those of them that differ between jobs
    folder: str = ""  # the job folder's name under the sweep root (hydra.sweep.subdir)
    state: JobState | None = None
    error: str | None = None  # bad input
    culprit: str | None = None  # the override the error is about

    def record(self) -> dict[str, Any]:
        return {"num": self.num, "overrides": self.overrides, "folder": self.folder}


@dataclass
class Plan:
    sweep_dir: str  # as the jobs resolve hydra.sweep.dir (relative to the working directory, or absolute)
    config_name: str
    task_overrides: list[str]
    sweeper_params: dict[str, str]
    argv: list[str]
    jobs: list[PlannedJob] = field(default_factory=list)
    invocation: int | None = None
    t0: float = field(default_factory=time.monotonic)


PLAN: Plan | None = None  # this process's sweep (set by preflight; read by the RunDirGuard callback and report)


def _fail(msg: str) -> None:
    print(f"kfa: error: {msg}", file=sys.stderr)
    sys.exit(2)


def compose_error(exc: BaseException, overrides: list[str] | tuple[str, ...] = ()) -> str:
    """Hydra's composition error as kfa's one line (``<key>: <problem>``, kfa.launch.compose_errors)."""
    return explain(exc, list(overrides), lambda node: [])


def _key(override: str) -> str:
    return override.split("=", 1)[0].lstrip("+~")


def take_dry_run(argv: list[str]) -> tuple[list[str], bool]:
    """``+dry_run=true`` (also ``++dry_run``, ``dry_run``) out of the command line."""
    rest, dry = [], False
    for arg in argv:
        m = re.fullmatch(r"\+{0,2}dry_run=(.*)", arg)
        if not m:
            rest.append(arg)
            continue
        value = m.group(1).strip().strip("'\"").lower()
        if value not in ("true", "false", "1", "0", "yes", "no"):
            _fail(f"dry_run: expected true or false, got {m.group(1)!r}")
        dry = value in ("true", "1", "yes")
    return rest, dry


def quote(value: str) -> str:
    """A Hydra override value that stays one string whatever it holds."""
    if re.fullmatch(r"[A-Za-z0-9_./-]+", value):
        return value
    return "'" + value.replace("\\", "\\\\").replace("'", "\\'") + "'"


def culprit(job: PlannedJob, error: str) -> str:
    """The override of ``job`` that ``error`` is about: the one whose key the message names
    (``reward.terms.x: ...``), else the one whose value it quotes (a file name), else the job's
    swept overrides."""
    m = re.match(r"\s*([A-Za-z_][\w.\-/\[\]]*):\s", error)
    msg_key = m.group(1) if m else None
    ordered = job.swept + [o for o in job.overrides if o not in job.swept]
    if msg_key:
        for o in ordered:
            k = _key(o)
            if k == msg_key or k.startswith(msg_key + ".") or msg_key.startswith(k + ".") or msg_key.startswith(k + "/"):
                return o
    for o in ordered:
        value = o.split("=", 1)[1].strip("'\"") if "=" in o else ""
        if len(value) >= 2 and value in error:
            return o
    return " ".join(job.swept) or " ".join(job.overrides) or "no overrides"


def preflight(argv: list[str]) -> list[str]:
    """Check a sweep before Hydra runs it (see the module docstring). Returns the command line
    for Hydra: ``dry_run`` taken out, ``hydra.sweep.dir`` pinned; exits 2 on bad input, and
    after a dry run. Anything this does not understand is left to Hydra, which reports it."""
    global PLAN
    argv, dry = take_dry_run(argv)
    try:
        args = get_args_parser().parse_args(argv)
    except SystemExit:
        return argv
    if args.help or args.hydra_help or args.cfg or args.info or args.shell_completion:
        return argv
    register_schema()
    register_resolvers()
    try:
        hydra = make_hydra(args)
    except Exception:
        return argv
    try:
        plan = _plan(hydra, args, argv, dry)
    finally:
        GlobalHydra.instance().clear()
    if plan is None:
        return argv
    PLAN = plan
    return plan.argv


def _plan(hydra: Any, args: Any, argv: list[str], dry: bool) -> Plan | None:
    config_name = args.config_name or CONFIG_NAME
    overrides = list(args.overrides)
    mode = hydra.get_mode(config_name=config_name, overrides=overrides)
    if not (args.multirun or mode == RunMode.MULTIRUN):
        if dry:
            _dry_single(hydra, config_name, overrides)
        return None
    if mode != RunMode.MULTIRUN:
        overrides.append("hydra.mode=MULTIRUN")  # as Hydra's own main adds it

    def master_config(ovr: list[str]) -> Any:
        cfg = hydra.compose_config(config_name=config_name, overrides=ovr, run_mode=RunMode.MULTIRUN,
                                   with_log_configuration=False)
        HydraConfig.instance().set_config(cfg)
        return cfg

    try:
        master = master_config(overrides)
    except Exception as exc:
        if dry:
            _fail(compose_error(exc))
        return None  # Hydra reports it the same way
    sweeper = OmegaConf.select(master, "hydra.sweeper._target_")
    if sweeper != BASIC_SWEEPER:
        print(f"kfa: note: hydra/sweeper {sweeper}: kfa's pre-flight, sweep.json and the resume of a sweep need "
              "Hydra's basic sweeper; each job still records its status", file=sys.stderr)
        return None
    sweep_dir = str(OmegaConf.select(master, "hydra.sweep.dir"))
    if not any(_key(o) == "hydra.sweep.dir" for o in args.overrides):
        pin = f"hydra.sweep.dir={quote(sweep_dir)}"
        overrides.append(pin)
        argv = [*argv, pin]
        master = master_config(overrides)
        sweep_dir = str(OmegaConf.select(master, "hydra.sweep.dir"))
    params = OmegaConf.to_container(master.hydra.sweeper.params, resolve=False) if master.hydra.sweeper.get("params") else {}
    task = list(OmegaConf.to_container(master.hydra.overrides.task, resolve=False))
    plan = Plan(sweep_dir=sweep_dir, config_name=config_name, task_overrides=task,
                sweeper_params={str(k): str(v) for k, v in (params or {}).items()}, argv=argv)
    try:
        configs = _expand(hydra, master, plan)
    except Exception as exc:  # e.g. hydra.sweeper.params that do not parse
        if dry:
            _fail(compose_error(exc))
        return None  # Hydra reports it the same way
    check_same_sweep(plan)
    _validate(plan, configs)
    bad = [j for j in plan.jobs if j.error]
    if dry:
        _print_dry(plan)
        sys.exit(2 if bad else 0)
    if bad:
        for j in bad:
            print(f"kfa: error: job {j.num} ({j.culprit}): {j.error}", file=sys.stderr)
        sys.exit(2)
    skipped = sum(j.state is not None and j.state.kind == "done" for j in plan.jobs)
    resumed = sum(j.state is not None and j.state.kind == "resume" for j in plan.jobs)
    again = sum(j.state is not None and j.state.kind == "failed" for j in plan.jobs)
    extra = ", ".join(f"{n} {what}" for n, what in ((skipped, "done before (skipped)"), (resumed, "continue from a checkpoint"),
                                                     (again, "failed before (run again)")) if n)
    print(f"kfa: sweep {sweep_dir}: {len(plan.jobs)} jobs pass the pre-flight ({time.monotonic() - plan.t0:.1f} s)"
          + (f"; {extra}" if extra else ""), file=sys.stderr)
    return plan


def _expand(hydra: Any, master: Any, plan: Plan) -> list[Any]:
    """``plan.jobs`` from Hydra's basic sweeper; returns each job's full config (None where it
    does not compose)."""
    parser = OverridesParser.create(config_loader=hydra.config_loader)
    parsed = parser.parse_overrides([f"{k}={v}" for k, v in plan.sweeper_params.items()] + plan.task_overrides)
    swept = {o.get_key_element() for o in parsed if o.is_sweep_override()}
    batch = BasicSweeper.split_arguments(parsed, None)[0]  # the jobs and their numbers, as the sweeper makes them
    configs = []
    for num, ovr in enumerate(batch):
        job = PlannedJob(num, list(ovr), [o for o in ovr if o.split("=", 1)[0] in swept])
        plan.jobs.append(job)
        try:
            cfg = hydra.config_loader.load_sweep_config(master, list(ovr))
            with open_dict(cfg):
                cfg.hydra.job.id = num
                cfg.hydra.job.num = num
            HydraConfig.instance().set_config(cfg)
            job.folder = str(OmegaConf.select(cfg, "hydra.sweep.subdir"))
            configs.append(cfg)
        except Exception as exc:
            job.error = compose_error(exc, list(ovr))
            job.culprit = culprit(job, job.error)
            configs.append(None)
    return configs


def _validate(plan: Plan, configs: list[Any]) -> None:
    """``kfa.launch.app.setup`` for each job that will run (as it will run: a job that continues is
    checked with its checkpoint as ``resume``)."""
    from kfa.launch.app import setup  # torch and rsl-rl: only when a sweep is checked

    root = Path(plan.sweep_dir)
    for job, cfg in zip(plan.jobs, configs):
        if cfg is None:
            continue
        job.state = job_state(root / job.folder)
        if job.state.kind == "done":
            continue
        HydraConfig.instance().set_config(cfg)
        task = copy.deepcopy(cfg)
        with read_write(task), open_dict(task):
            del task["hydra"]
            if job.state.kind == "resume":
                task.resume = str(job.state.checkpoint)
        try:
            setup(validate_config(task), root / job.folder, progress=False)
        except KfaError as exc:
            job.error = " ".join(str(exc).split())
        except Exception as exc:
            job.error = one_line(exc)
        if job.error:
            job.culprit = culprit(job, job.error)


def check_same_sweep(plan: Plan) -> None:
    """A sweep root that holds another sweep (other overrides, other experiment, other job
    folders) is refused with one line."""
    root = Path(plan.sweep_dir)
    want = [j.record() for j in plan.jobs]
    rec = read_json(root / SWEEP)
    where = f"hydra.sweep.dir={plan.sweep_dir}"
    if rec:
        have = rec.get("jobs") or []
        if have == want and rec.get("config_name", CONFIG_NAME) == plan.config_name:
            return
        started = " ".join(rec.get("task_overrides") or [])
        if len(have) != len(want):
            diff = f"{len(have)} jobs there, {len(want)} in this command"
        else:
            i = next((i for i, (a, b) in enumerate(zip(have, want)) if a != b), 0)
            diff = (f"its job {i} is [{' '.join(have[i].get('overrides', []))}] in {have[i].get('folder')}, this "
                    f"command's is [{' '.join(want[i]['overrides'])}] in {want[i]['folder']}") if have else "no jobs"
        _fail(f"{where}: holds a different sweep ({diff}); it was started with: {started}. Use another "
              "hydra.sweep.dir, or that sweep's overrides to continue it")
    multirun = root / "multirun.yaml"
    if multirun.is_file():  # a sweep from before sweep.json
        try:
            old = list(OmegaConf.load(multirun).hydra.overrides.task)
        except Exception:
            old = None
        if old != plan.task_overrides:
            _fail(f"{where}: holds a different sweep (multirun.yaml: {' '.join(old or ['?'])}); use another "
                  "hydra.sweep.dir, or that sweep's overrides to continue it")


def _print_dry(plan: Plan) -> None:
    root = Path(plan.sweep_dir)
    print(f"kfa: dry run of the sweep {root} ({len(plan.jobs)} jobs; nothing runs, nothing is written)")
    for j in plan.jobs:
        if j.error:
            what = f"BAD INPUT ({j.culprit}): {j.error}"
        elif j.state is None or j.state.kind == "new":
            what = "ok, runs"
        else:
            what = {"done": "ok, skipped: done before (metrics.json)", "resume": f"ok, continues: {j.state.detail}",
                    "failed": f"ok, runs again: {j.state.detail}",
                    "restart": f"ok, runs from scratch: {j.state.detail}"}[j.state.kind]
        print(f"job {j.num}: {root / j.folder if j.folder else '?'}\n    {' '.join(j.overrides) or '(no overrides)'}"
              f"\n    {what}")
    bad = [j for j in plan.jobs if j.error]
    print(f"kfa: {len(bad)} of {len(plan.jobs)} jobs have bad input" if bad else
          f"kfa: all {len(plan.jobs)} jobs pass the pre-flight")


def _dry_single(hydra: Any, config_name: str, overrides: list[str]) -> None:
    """``+dry_run=true`` without ``-m``: check the one run, print where it would write, exit."""
    from kfa.launch.app import setup  # torch and rsl-rl: only when the run is checked

    try:
        cfg = hydra.compose_config(config_name=config_name, overrides=[*overrides, "hydra.mode=RUN"],
                                   run_mode=RunMode.RUN, with_log_configuration=False)
    except Exception as exc:
        _fail(compose_error(exc))
    HydraConfig.instance().set_config(cfg)
    run_dir = str(OmegaConf.select(cfg, "hydra.run.dir"))
    task = copy.deepcopy(cfg)
    with read_write(task), open_dict(task):
        del task["hydra"]
    try:
        setup(validate_config(task), Path(run_dir), progress=False)
    except KfaError as exc:
        _fail(" ".join(str(exc).split()))
    except Exception as exc:
        _fail(one_line(exc))
    print(f"kfa: dry run: the run passes the checks; it would write {run_dir}")
    sys.exit(0)


def start_invocation(sweep_dir: str) -> None:
    """Record this run of the sweep command in ``sweep.json`` (the RunDirGuard callback calls
    this when Hydra starts the sweep, after it recorded what existed)."""
    plan = PLAN
    if plan is None or os.path.abspath(plan.sweep_dir) != os.path.abspath(sweep_dir):
        return
    root = Path(plan.sweep_dir)
    root.mkdir(parents=True, exist_ok=True)
    rec = read_json(root / SWEEP) or {"kfa_sweep": 1, "created": now_iso(), "config_name": plan.config_name,
                                      "task_overrides": plan.task_overrides, "sweeper_params": plan.sweeper_params,
                                      "jobs": [j.record() for j in plan.jobs], "invocations": []}
    rec.setdefault("invocations", [])
    plan.invocation = len(rec["invocations"]) + 1
    rec["invocations"].append({"n": plan.invocation, "started": now_iso(), "argv": plan.argv,
                               "host": socket.gethostname(), "pid": os.getpid()})
    write_json(root / SWEEP, rec)


def report(interrupted: bool = False) -> int:
    """Print the sweep's summary (jobs done, failed, skipped, and not finished after Ctrl-C; each
    failed job's folder and reason), record it in ``sweep.json`` and return the exit status: 1 if
    a job failed, 130 if the sweep was interrupted, else 0."""
    plan = PLAN
    if plan is None or plan.invocation is None:
        return 130 if interrupted else 0
    root = Path(plan.sweep_dir)
    counts = {"done": 0, "failed": 0, "skipped": 0, "not finished": 0}
    listed = []
    for job in plan.jobs:
        st = read_json(root / job.folder / STATUS)
        status = st.get("status") if st.get("invocation") == plan.invocation else None
        if status in ("done", "skipped"):
            counts[status] += 1
            continue
        if status == "failed":
            kind, reason = "failed", st.get("reason") or "?"
        elif interrupted:
            kind, reason = "not finished", "interrupted" if status in ("running", "interrupted") else "did not start"
        elif status in ("running", "interrupted"):
            kind, reason = "failed", "ended without a status (killed?)"
        else:
            kind, reason = "failed", "no status from this run (the job did not start, or was killed)"
        counts[kind] += 1
        listed.append((kind, job, reason))
    sweep = read_json(root / SWEEP)
    for inv in sweep.get("invocations") or []:
        if inv.get("n") == plan.invocation:
            inv.update(ended=now_iso(), interrupted=interrupted, **{k.replace(" ", "_"): v for k, v in counts.items()})
    if sweep:
        write_json(root / SWEEP, sweep)
    unfinished = f", {counts['not finished']} not finished (interrupted)" if interrupted else ""
    print(f"kfa: sweep {root}: {len(plan.jobs)} jobs: {counts['done']} done, {counts['failed']} failed, "
          f"{counts['skipped']} skipped (done before){unfinished}", file=sys.stderr)
    for kind, job, reason in listed:
        print(f"kfa: {kind}: job {job.num} {root / job.folder}: {reason}", file=sys.stderr)
    if listed:
        print(f"kfa: the same command again (with hydra.sweep.dir={quote(plan.sweep_dir)}) skips the done jobs, "
              "continues interrupted ones and runs failed ones again", file=sys.stderr)
    if interrupted:
        return 130
    return 1 if counts["failed"] else 0
