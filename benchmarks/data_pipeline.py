"""Benchmark of the data pipeline: ``python -m kfa.data process`` then ``stats`` on synthetic clips.

Generates ``--clips`` clips (default 848, the size of the KungFuAthlete dataset) of ``--frames``
frames (default 500) in a temporary directory: variations of kfa's default motion (random window,
speed, heading, joint offsets) and, one in ten, a jump, all with a slow root height drift and
jitter. Prints the wall time of each stage, the peak resident memory (ru_maxrss of this process
and of the largest child process, the CLI and its workers included) and, since absolute seconds
move 2–3× between machines, ``ratio to bare baseline: X``: the wall time of ``process`` over that
of a bare baseline timed in the same run on the same clips, with the same number of worker
processes, that does only the essential work: load each clip, one forward-kinematics pass
(``kfa.motion.kinematics.forward_kinematics``) and scipy's Savitzky–Golay filter of its root
position and joints (kfa's default window). The baseline runs right before and right after
``process`` and the ratio uses their mean, so a load that changes during the run (a shared
machine) biases it less.

    python benchmarks/data_pipeline.py [--clips 848] [--frames 500] [--jobs 2]
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from scipy.signal import savgol_filter

from kfa.data.batch import run_many
from kfa.data.pipeline import find_motion_files, get_robot
from kfa.data.smoothing import SmoothParams
from kfa.data.synthetic import corrupt, jump_clip, variation
from kfa.motion.default_motion import SHIPPED
from kfa.motion.io import load_motion, save_motion
from kfa.motion.kinematics import forward_kinematics
from kfa.robot import default_robot


def generate(out_dir: Path, clips: int, frames: int) -> None:
    robot = default_robot()
    base = load_motion(SHIPPED, robot)
    jump = jump_clip(robot, duration=(frames - 1) / 50.0).motion
    for i in range(clips):
        if i % 10 == 9:
            m = replace(jump, root_pos=jump.root_pos + np.random.default_rng(i).uniform(-1, 1, 3) * [1, 1, 0])
        else:
            m = variation(base, frames, seed=i)
        save_motion(corrupt(m, drift=0.12, jitter=0.004, seed=i), out_dir / f"clip_{i:04d}.npz", "gmr_qpos")


def bare_clip(path: Path) -> None:
    """The essential work on one clip: load it, one FK pass, Savitzky–Golay of root position and joints."""
    robot = get_robot()
    motion = load_motion(path, robot)
    forward_kinematics(robot, motion)
    window = SmoothParams().frames(motion.num_frames, motion.fps)
    savgol_filter(np.concatenate([motion.root_pos, motion.joint_pos], axis=1), window, 3, axis=0, mode="interp")


def timed(argv: list[str]) -> float:
    """Wall time (s) of a fresh interpreter running ``argv``; its per-clip output is dropped, its
    stderr shown if it fails."""
    t = time.perf_counter()
    done = subprocess.run([sys.executable, *argv], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if done.returncode:
        raise SystemExit(f"{' '.join(argv[:3])} exited with status {done.returncode}:\n{done.stderr[-3000:]}")
    return time.perf_counter() - t


def run(cmd: list[str]) -> float:
    return timed(["-m", "kfa.data", *cmd])


def run_bare(raw: Path, jobs: int) -> float:
    """Wall time (s) of the bare baseline, in a fresh interpreter as ``process`` gets one."""
    return timed([__file__, "--bare", str(raw), "--jobs", str(jobs)])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clips", type=int, default=848)
    ap.add_argument("--frames", type=int, default=500)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--bare", type=Path, help=argparse.SUPPRESS)  # internal: run the bare baseline on this folder
    a = ap.parse_args()
    if a.bare:
        res = run_many(bare_clip, [(f,) for f in find_motion_files([a.bare])], a.jobs, progress=False)
        if res.failed:
            raise SystemExit(f"bare baseline failed on {len(res.failed)} clip(s): {res.failed[0]}")
        return
    with tempfile.TemporaryDirectory(prefix="kfa_data_bench_") as tmp:
        raw, out = Path(tmp) / "raw", Path(tmp) / "processed"
        raw.mkdir()
        t = time.perf_counter()
        generate(raw, a.clips, a.frames)
        t_gen = time.perf_counter() - t
        t_before = run_bare(raw, a.jobs)
        t_proc = run(["process", str(raw), str(out), "--jobs", str(a.jobs), "--quiet"])
        t_after = run_bare(raw, a.jobs)
        t_stats = run(["stats", str(out), "--jobs", str(a.jobs), "--quiet", "--csv", str(Path(tmp) / "stats.csv")])
        t_resume = run(["process", str(raw), str(out), "--jobs", str(a.jobs), "--quiet"])
        n_out = len(list(out.glob("*.npz")))
    kib = 1024.0
    self_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / kib
    child_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / kib
    print(f"clips: {a.clips} x {a.frames} frames, jobs {a.jobs}, outputs written: {n_out}")
    print(f"generate (not timed as pipeline): {t_gen:.1f} s")
    t_bare = 0.5 * (t_before + t_after)
    print(f"bare baseline (load, one FK pass, Savitzky–Golay): {t_bare:.1f} s "
          f"(before process {t_before:.1f} s, after {t_after:.1f} s)")
    print(f"process: {t_proc:.1f} s   stats: {t_stats:.1f} s   process + stats: {t_proc + t_stats:.1f} s wall")
    print(f"resumed process (all outputs present): {t_resume:.1f} s")
    print(f"ratio to bare baseline: {t_proc / t_bare:.2f}")
    print(f"peak memory: this process {self_mb:.0f} MiB, largest child {child_mb:.0f} MiB")


if __name__ == "__main__":
    main()
