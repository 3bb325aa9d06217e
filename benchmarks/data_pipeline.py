"""Benchmark of the data pipeline: ``python -m kfa.data process`` then ``stats`` on synthetic clips.

Generates ``--clips`` clips (default 848, the size of the KungFuAthlete dataset) of ``--frames``
frames (default 500) in a temporary directory: variations of kfa's default motion (random window,
speed, heading, joint offsets) and, one in ten, a jump, all with a slow root height drift and
jitter. Prints the wall time of each stage and the peak resident memory (ru_maxrss of this process
and of the largest child process, the CLI and its workers included).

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

from kfa.data.synthetic import corrupt, jump_clip, variation
from kfa.motion.default_motion import SHIPPED
from kfa.motion.io import load_motion, save_motion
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


def run(cmd: list[str]) -> float:
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "kfa.data", *cmd], check=True)
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--clips", type=int, default=848)
    ap.add_argument("--frames", type=int, default=500)
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="kfa_data_bench_") as tmp:
        raw, out = Path(tmp) / "raw", Path(tmp) / "processed"
        raw.mkdir()
        t = time.perf_counter()
        generate(raw, a.clips, a.frames)
        t_gen = time.perf_counter() - t
        t_proc = run(["process", str(raw), str(out), "--jobs", str(a.jobs), "--quiet"])
        t_stats = run(["stats", str(out), "--jobs", str(a.jobs), "--quiet", "--csv", str(Path(tmp) / "stats.csv")])
        t_resume = run(["process", str(raw), str(out), "--jobs", str(a.jobs), "--quiet"])
        n_out = len(list(out.glob("*.npz")))
    kib = 1024.0
    self_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / kib
    child_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / kib
    print(f"clips: {a.clips} x {a.frames} frames, jobs {a.jobs}, outputs written: {n_out}")
    print(f"generate (not timed as pipeline): {t_gen:.1f} s")
    print(f"process: {t_proc:.1f} s   stats: {t_stats:.1f} s   process + stats: {t_proc + t_stats:.1f} s wall")
    print(f"resumed process (all outputs present): {t_resume:.1f} s")
    print(f"peak memory: this process {self_mb:.0f} MiB, largest child {child_mb:.0f} MiB")


if __name__ == "__main__":
    main()
