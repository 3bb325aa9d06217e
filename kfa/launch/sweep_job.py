"""One job of a kfa sweep (``python -m kfa.run -m ...``), run so that it never stops the sweep.

A job reads its folder first and decides (:func:`job_state`):

- ``metrics.json`` is there: the job is done; it is skipped (status ``skipped``).
- ``error.txt`` is there (or ``status.json`` says ``failed``): the job failed in an earlier run and
  runs again from scratch (what the failed attempt wrote is removed; its reason stays in
  ``status.json: previous``).
- ``train/model_<N>.pt`` is there: the job was interrupted; it continues from its newest readable
  checkpoint through kfa's ``resume`` mechanism (``resume=<job folder>``). Checkpoints that cannot
  be read (half written when the job was killed) are renamed ``model_<N>.pt.corrupt``, and
  ``train/metrics.jsonl`` lines after iteration N are dropped, so the resumed run logs each
  iteration once.
- otherwise it runs from scratch.

Whatever the job raises (bad input found late, such as a checkpoint deleted after the sweep's
pre-flight, or a failure during training or evaluation) is written to ``error.txt`` in the job
folder: the first line is the one-line reason, then the traceback. The job is marked ``failed``
in ``status.json`` and returns normally, so the launcher (basic, joblib, submitit) goes on with
the other jobs. ``status.json`` (written by the job itself, atomically) holds ``job``, ``status``
(``running``, ``done``, ``skipped``, ``failed``, ``interrupted``), ``reason``, ``overrides``,
``invocation`` (which run of the sweep command wrote it; see ``kfa.launch.sweep``), ``attempt``,
``resumed_from`` and times.
"""

from __future__ import annotations

import copy
import json
import logging
import os
import shutil
import socket
import sys
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

from omegaconf import DictConfig, OmegaConf, open_dict

from kfa.errors import KfaError
from kfa.files import atomic_write, write_json
from kfa.launch.sweep_output import prefixed_output

STATUS = "status.json"
ERROR = "error.txt"
METRICS = "metrics.json"
SWEEP = "sweep.json"
KEEP = {".hydra", STATUS}  # what a fresh attempt keeps of an earlier one (and Hydra's *.log job logs)
log = logging.getLogger("kfa")


def now_iso() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%S%z")


def read_json(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(Path(path).read_text())
        return data if isinstance(data, dict) else {}
    except (OSError, ValueError):
        return {}


def checkpoint_number(path: Path) -> int:
    return int(path.stem.split("_", 1)[1])


def checkpoints(train_dir: Path) -> list[Path]:
    """``model_<N>.pt`` of a ``train/`` folder, newest (largest N) first."""
    if not train_dir.is_dir():
        return []
    found = [p for p in train_dir.glob("model_*.pt") if p.stem.split("_", 1)[1].isdigit()]
    return sorted(found, key=checkpoint_number, reverse=True)


def readable(ckpt: Path) -> bool:
    """True when torch can read the checkpoint (a file half written by a killed job cannot)."""
    import torch

    try:
        torch.load(ckpt, map_location="cpu", weights_only=False)
        return True
    except Exception:
        return False


@dataclass
class JobState:
    """What a job folder says about the job: ``new``, ``done``, ``failed`` (runs again from
    scratch), ``resume`` (from ``checkpoint``) or ``restart`` (interrupted before its first
    checkpoint). ``corrupt``: newer checkpoints that cannot be read."""

    kind: str
    detail: str = ""
    checkpoint: Path | None = None
    corrupt: tuple[Path, ...] = ()


def job_state(job_dir: Path) -> JobState:
    """Read-only: the pre-flight and the job itself decide alike."""
    job_dir = Path(job_dir)
    if not job_dir.is_dir():
        return JobState("new")
    if (job_dir / METRICS).is_file():
        return JobState("done", "metrics.json exists")
    status = read_json(job_dir / STATUS)
    if (job_dir / ERROR).is_file() or status.get("status") == "failed":
        return JobState("failed", f"failed before: {first_line(job_dir / ERROR) or status.get('reason') or '?'}")
    corrupt = []
    for ckpt in checkpoints(job_dir / "train"):
        if readable(ckpt):
            return JobState("resume", f"resumes from train/{ckpt.name}", ckpt, tuple(corrupt))
        corrupt.append(ckpt)
    if any(e.name not in KEEP and e.suffix != ".log" for e in job_dir.iterdir()):
        return JobState("restart", "interrupted before its first checkpoint", None, tuple(corrupt))
    return JobState("new")


def first_line(path: Path) -> str:
    try:
        with open(path) as f:
            return f.readline().strip()
    except OSError:
        return ""


def one_line(exc: BaseException) -> str:
    """The reason a job failed, on one line: a kfa error's own message, else the exception type
    and the first line of its message."""
    if isinstance(exc, KfaError):
        text = str(exc)
    else:
        msg = str(exc).strip().splitlines()
        text = f"{type(exc).__name__}: {msg[0]}" if msg else type(exc).__name__
        if isinstance(exc, SystemExit):
            text = f"the job called sys.exit({exc.code!r})"
    return " ".join(text.split()) or type(exc).__name__


def clear_attempt(job_dir: Path) -> None:
    """Remove what an earlier attempt wrote into the job folder (not ``.hydra``, Hydra's job logs
    or ``status.json``)."""
    for entry in job_dir.iterdir():
        if entry.name in KEEP or entry.suffix == ".log":
            continue
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry)
        else:
            entry.unlink()


def truncate_jsonl(path: Path, last_iteration: int) -> None:
    """Drop ``metrics.jsonl`` rows after ``last_iteration`` (logged after the checkpoint the
    job resumes from: the resumed run logs them again)."""
    if not path.is_file():
        return
    kept = []
    for line in path.read_text().splitlines():
        try:
            it = json.loads(line).get("iteration")
        except ValueError:
            continue  # a row cut off by the kill
        if it is None or int(it) <= last_iteration:
            kept.append(line)
    atomic_write(path, lambda tmp: tmp.write_text("".join(f"{x}\n" for x in kept)))


def current_invocation(sweep_dir: Path) -> int | None:
    inv = read_json(Path(sweep_dir) / SWEEP).get("invocations") or []
    return int(inv[-1]["n"]) if inv else None


def job_prefix(num: int, sweep_dir: Path) -> str:
    """``[job 3] ``: what starts each console line of job ``num``, its number right-aligned to
    the sweep's largest (from ``sweep.json``)."""
    jobs = read_json(Path(sweep_dir) / SWEEP).get("jobs") or []
    width = len(str(max(len(jobs) - 1, num)))
    return f"[job {num:>{width}}] "


def run_job(cfg: DictConfig, job_dir: Path, sweep_dir: Path, num: int, overrides: list[str],
            run: Callable[[DictConfig], Any]) -> dict[str, Any]:
    """Run one sweep job with ``run(cfg)`` (train and evaluate into ``job_dir``), isolated:
    returns the job's status and never raises, except on Ctrl-C (KeyboardInterrupt), which stops
    the sweep (the job is marked ``interrupted`` and continues on the next run). Each line the
    job prints starts with :func:`job_prefix` (jobs of a parallel launcher share the console)."""
    with prefixed_output(job_prefix(num, sweep_dir)):
        return _run_job(cfg, job_dir, sweep_dir, num, overrides, run)


def _run_job(cfg: DictConfig, job_dir: Path, sweep_dir: Path, num: int, overrides: list[str],
             run: Callable[[DictConfig], Any]) -> dict[str, Any]:
    job_dir = Path(os.path.abspath(job_dir))
    job_dir.mkdir(parents=True, exist_ok=True)
    prev = read_json(job_dir / STATUS)
    history = list(prev.get("previous") or [])
    if prev.get("status") in ("failed", "interrupted", "running"):
        history.append({k: prev.get(k) for k in ("status", "reason", "invocation", "started", "ended")})
    status: dict[str, Any] = {"job": num, "status": "running", "reason": None, "overrides": list(overrides),
                              "folder": str(job_dir), "invocation": current_invocation(sweep_dir),
                              "attempt": int(prev.get("attempt") or 0), "resumed_from": None,
                              "started": now_iso(), "ended": None, "host": socket.gethostname(), "pid": os.getpid(),
                              "previous": history[-20:]}
    state = job_state(job_dir)
    if state.kind == "done":
        status.update(status="skipped", reason="metrics.json exists (done in an earlier run)", ended=now_iso(),
                      attempt=max(1, status["attempt"]), done_at=prev.get("ended") if prev.get("status") == "done"
                      else prev.get("done_at"))
        write_json(job_dir / STATUS, status)
        log.info("job %d: %s has metrics.json; skipped", num, job_dir)
        return {"status": "skipped"}
    status["attempt"] += 1
    job_cfg = cfg
    try:
        if state.kind == "resume":
            for bad in state.corrupt:  # half written when the job was killed
                os.replace(bad, bad.with_name(bad.name + ".corrupt"))
            last = checkpoint_number(state.checkpoint)
            truncate_jsonl(job_dir / "train" / "metrics.jsonl", last)
            job_cfg = copy.deepcopy(cfg)
            with open_dict(job_cfg):
                job_cfg.resume = str(job_dir)
            status["resumed_from"] = f"train/{state.checkpoint.name}"
            log.info("job %d: continues from %s", num, state.checkpoint)
        elif state.kind in ("failed", "restart"):
            clear_attempt(job_dir)
            (job_dir / ERROR).unlink(missing_ok=True)
        write_json(job_dir / STATUS, status)
        try:
            run(job_cfg)
        except shutil.SameFileError:
            if state.kind != "resume":
                raise
            run_from_copy(job_cfg, job_dir, state.checkpoint, run)
        if job_cfg is not cfg:  # the job's config is the sweep's, not "resume from myself"
            atomic_write(job_dir / "resolved_config.yaml", lambda tmp: OmegaConf.save(cfg, tmp, resolve=True))
    except KeyboardInterrupt:
        status.update(status="interrupted", reason="interrupted (Ctrl-C)", ended=now_iso())
        write_json(job_dir / STATUS, status)
        raise
    except (Exception, SystemExit) as exc:
        reason = one_line(exc)
        tb = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
        atomic_write(job_dir / ERROR, lambda tmp: tmp.write_text(f"{reason}\n{tb}"))
        status.update(status="failed", reason=reason, ended=now_iso())
        write_json(job_dir / STATUS, status)
        print(f"kfa: job {num} failed: {reason} (traceback in {job_dir / ERROR})", file=sys.stderr)
        if os.environ.get("HYDRA_FULL_ERROR") == "1":
            print(tb, file=sys.stderr)
        return {"status": "failed", "reason": reason}
    status.update(status="done", ended=now_iso())
    write_json(job_dir / STATUS, status)
    return {"status": "done"}


def run_from_copy(cfg: DictConfig, job_dir: Path, ckpt: Path, run: Callable[[DictConfig], Any]) -> None:
    """A job killed after its last training iteration has nothing left to train; the algorithms
    then copy the resumed checkpoint into ``train/``, which fails when it is already there.
    Resume from a copy beside ``train/`` instead (removed afterwards)."""
    copy = job_dir / ckpt.name
    shutil.copy2(ckpt, copy)
    try:
        with open_dict(cfg):
            cfg.resume = str(copy)
        run(cfg)
    finally:
        copy.unlink(missing_ok=True)
