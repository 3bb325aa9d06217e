"""Running one clip-level function over many files in parallel (ProcessPoolExecutor), with a tqdm
progress bar on a terminal; a failing clip is recorded (file, reason) and does not stop the others."""

from __future__ import annotations

import os
import sys
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from functools import partial
from pathlib import Path
from typing import Any, Callable

from tqdm import tqdm

from kfa.data.pipeline import ProcessOptions, find_motion_files, get_robot, output_suffix, process_clip
from kfa.errors import KfaError
from kfa.registry import REGISTRY


@dataclass
class BatchResult:
    """results: (file, value) in input order for the clips that succeeded; failed: (file, reason);
    skipped: files whose output already existed."""

    results: list[tuple[str, Any]] = field(default_factory=list)
    failed: list[tuple[str, str]] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)


def _reason(exc: BaseException) -> str:
    if isinstance(exc, (KfaError, ValueError)):
        return str(exc)
    return f"{type(exc).__name__}: {exc}"


def _call(fn: Callable, args: tuple) -> tuple[bool, Any]:
    try:
        return True, fn(*args)
    except Exception as exc:  # a clip's failure is data for the summary, never fatal to the batch
        return False, _reason(exc)


def run_many(fn: Callable, items: list[tuple], jobs: int = 2, desc: str = "clips",
             progress: bool = True, robot: str = "g1_29dof") -> BatchResult:
    """``fn(*item)`` for every item; item[0] names the clip. ``jobs`` ≤ 1 runs in this process.
    The progress bar (``progress``) is drawn only when stderr is a terminal.

    The motion-format plugins and the robot ``robot`` are loaded here first, so that forked workers
    inherit them instead of each importing and compiling them again.
    """
    out = BatchResult()
    if items:
        REGISTRY.load("motion_format")
        get_robot(robot)
    done: dict[int, tuple[bool, Any]] = {}
    show = progress and bool(items) and sys.stderr.isatty()
    bar = tqdm(total=len(items), desc=desc, unit="clip", disable=not show, dynamic_ncols=True)
    if jobs <= 1 or len(items) <= 1:
        for i, item in enumerate(items):
            done[i] = _call(fn, item)
            bar.update()
    else:
        with ProcessPoolExecutor(max_workers=min(jobs, len(items))) as pool:
            futures = {pool.submit(_call, fn, item): i for i, item in enumerate(items)}
            for fut in as_completed(futures):
                done[futures[fut]] = fut.result()
                bar.update()
    bar.close()
    for i, item in enumerate(items):
        ok, value = done[i]
        (out.results if ok else out.failed).append((str(item[0]), value))
    return out


def output_path(inp: Path, in_dir: Path, out_dir: Path, suffix: str = ".npz") -> Path:
    """``out_dir`` / (path of ``inp`` relative to ``in_dir``) with ``suffix``."""
    return out_dir / inp.relative_to(in_dir).with_suffix(suffix)


def process_dir(in_dir: str | Path, out_dir: str | Path, opts: ProcessOptions | None = None, jobs: int = 2,
                force: bool = False, progress: bool = True) -> BatchResult:
    """fix-height → smooth → BeyondMimic ``.npz`` for every motion file under ``in_dir``; results
    hold each written clip's :class:`~kfa.data.quality.ClipQuality`.

    Resumable: an existing output (outputs are written atomically, so existing = finished) is
    skipped unless ``force``.
    """
    in_dir, out_dir = Path(in_dir), Path(out_dir)
    if not in_dir.is_dir():
        raise KfaError(f"{in_dir}: not a directory")
    if in_dir.resolve() == out_dir.resolve():
        raise KfaError(f"{out_dir}: output directory is the input directory; choose another one")
    opts = opts or ProcessOptions()
    files = [f for f in find_motion_files([in_dir]) if out_dir.resolve() not in f.resolve().parents]
    items, skipped, seen, clash = [], [], {}, []
    for f in files:
        out = output_path(f, in_dir, out_dir, output_suffix(opts.fmt))
        if out in seen:
            clash.append((str(f), f"output {out} is also the output of {seen[out]}"))
            continue
        seen[out] = f
        if out.exists() and not force:
            skipped.append(str(f))
        else:
            items.append((f, out))
    result = run_many(partial(_process_item, opts=opts), items, jobs, desc="process", progress=progress, robot=opts.robot)
    result.skipped = skipped
    result.failed = clash + result.failed
    return result


def _process_item(inp: Path, out: Path, opts: ProcessOptions):
    return process_clip(inp, out, opts)


def default_jobs() -> int:
    return min(2, os.cpu_count() or 1)


__all__ = ["BatchResult", "run_many", "output_path", "process_dir", "default_jobs"]
