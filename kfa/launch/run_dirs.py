"""Remove only what a failed run created.

On bad input ``kfa.run`` removes the run folder it made, but never a folder or file that existed
before the run: with ``hydra.run.dir=.`` (or any existing folder) only the ``.hydra`` folder and
job log this run added are removed. Hydra creates the run folder before kfa's code runs, so a
Hydra callback (:class:`RunDirGuard`, registered in ``conf/config.yaml``) records what existed at
``on_run_start`` / ``on_multirun_start``. For sweeps the record is a file ``.kfa_sweep.json`` in the
sweep folder, so jobs in other processes (joblib, SLURM) can read it; a sweep whose every job
failed on bad input leaves no sweep folder behind. The same callback starts the sweep's record of
its jobs, ``sweep.json`` (``kfa.launch.sweep.start_invocation``).
"""

from __future__ import annotations

import atexit
import json
import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf

from kfa.launch.sweep import start_invocation

SWEEP_RECORD = ".kfa_sweep.json"
HYDRA_SWEEP_FILES = {"multirun.yaml", SWEEP_RECORD, "sweep.json"}


@dataclass
class DirRecord:
    """What existed at a folder before a run: ``existed`` and its entries, plus the missing
    ancestors the run will create (outermost first)."""

    path: str
    existed: bool
    entries: list[str] = field(default_factory=list)
    new_parents: list[str] = field(default_factory=list)

    @classmethod
    def take(cls, path: str | Path) -> "DirRecord":
        p = Path(os.path.abspath(path))
        new_parents = []
        for a in reversed(p.parents):
            if not a.exists():
                new_parents.append(str(a))
        existed = p.is_dir()
        return cls(str(p), existed, sorted(e.name for e in p.iterdir()) if existed else [], new_parents)


_RUN_RECORDS: dict[str, DirRecord] = {}
def _remove_new_parents(record: DirRecord) -> None:
    for parent in reversed(record.new_parents):  # innermost first; only while empty
        try:
            Path(parent).rmdir()
        except OSError:
            return


def remove_created(run_dir: Path, record: DirRecord | None) -> None:
    """Remove what a failed run added under ``run_dir``; with no record (unknown), remove nothing."""
    run_dir = Path(os.path.abspath(run_dir))
    if record is None or Path(record.path) != run_dir or not run_dir.is_dir():
        return
    if not record.existed:
        shutil.rmtree(run_dir, ignore_errors=True)
        _remove_new_parents(record)
        return
    before = set(record.entries)
    for entry in run_dir.iterdir():
        if entry.name in before:
            continue
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry, ignore_errors=True)
        else:
            entry.unlink(missing_ok=True)


def record_for_job(run_dir: Path, hydra_cfg: Any) -> DirRecord | None:
    """The record of ``run_dir`` taken before this run: a single run's from this process, a sweep
    job's derived from the sweep record (a job folder is new unless the sweep folder held it).
    None when unknown: then nothing is removed."""
    run_dir = Path(os.path.abspath(run_dir))
    if str(run_dir) in _RUN_RECORDS:
        return _RUN_RECORDS[str(run_dir)]
    sweep_dir = Path(os.path.abspath(str(hydra_cfg.sweep.dir)))
    rec_file = sweep_dir / SWEEP_RECORD
    if run_dir.parent != sweep_dir or not rec_file.is_file():
        return None
    sweep = DirRecord(**json.loads(rec_file.read_text()))
    if run_dir.name in sweep.entries:  # a reused job folder: what it held before is unknown, keep it all
        return None
    return DirRecord(str(run_dir), False)


class RunDirGuard(Callback):
    """Records what existed before Hydra creates the run (or sweep) folder."""

    def on_run_start(self, config: DictConfig, **kwargs: Any) -> None:
        path = OmegaConf.select(config, "hydra.run.dir")
        if path is not None:
            rec = DirRecord.take(str(path))
            _RUN_RECORDS[rec.path] = rec

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        path = OmegaConf.select(config, "hydra.sweep.dir")
        if path is None:
            return
        rec = DirRecord.take(str(path))
        Path(rec.path).mkdir(parents=True, exist_ok=True)
        tmp = Path(rec.path) / f"{SWEEP_RECORD}.tmp"
        tmp.write_text(json.dumps(rec.__dict__))
        os.replace(tmp, Path(rec.path) / SWEEP_RECORD)
        start_invocation(rec.path)  # sweep.json: the jobs and this run of the command (kfa.launch.sweep)

        atexit.register(finish_sweep, rec.path)  # also when a failed job ends the sweep early

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        path = OmegaConf.select(config, "hydra.sweep.dir")
        if path is not None:
            finish_sweep(str(path))


def _only_bookkeeping(job_dir: Path) -> bool:
    """True for a job folder with nothing but ``.hydra`` and job logs (a job that failed, or was
    stopped, before it wrote anything)."""
    return all(e.name == ".hydra" or e.suffix == ".log" for e in job_dir.iterdir())


def finish_sweep(path: str) -> None:
    """Drop the sweep record; when every job failed on bad input, drop what the sweep created."""
    sweep_dir = Path(os.path.abspath(path))
    rec_file = sweep_dir / SWEEP_RECORD
    if not rec_file.is_file():
        return
    rec = DirRecord(**json.loads(rec_file.read_text()))
    rec_file.unlink(missing_ok=True)
    for entry in sweep_dir.iterdir():  # job folders this sweep made that hold only Hydra's bookkeeping
        if entry.name not in rec.entries and entry.is_dir() and _only_bookkeeping(entry):
            shutil.rmtree(entry, ignore_errors=True)
    left = {e.name for e in sweep_dir.iterdir()} - set(rec.entries)
    if left <= HYDRA_SWEEP_FILES:  # every job failed on bad input (or there were none)
        if rec.existed:
            for name in left:
                (sweep_dir / name).unlink(missing_ok=True)
        else:
            shutil.rmtree(sweep_dir, ignore_errors=True)
            _remove_new_parents(rec)
