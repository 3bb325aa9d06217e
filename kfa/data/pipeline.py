"""Clip-level operations shared by the command line and the batch runner: load and check a clip,
fix its height, smooth it, write it, and compute its class and statistics."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

from kfa.data.classify import Classification, ContactParams, classify_heights
from kfa.data.height import HeightParams, HeightResult, fix_height, floor_trend_message
from kfa.data.quality import ClipQuality, smoothed_quality
from kfa.data.smoothing import SmoothParams, smooth_clip
from kfa.data.stats import ClipStats, clip_stats
from kfa.errors import KfaError
from kfa.motion.ground import GroundHeights, ground_heights
from kfa.motion.io import load_motion, save_motion
from kfa.motion.kinematics import body_poses, forward_kinematics, reuse_poses
from kfa.motion.motion import Motion
from kfa.registry import REGISTRY
from kfa.robot import default_robot

FORMATS = {"beyondmimic": "beyondmimic", "gmr": "gmr_qpos", "gmr_qpos": "gmr_qpos", "lafan_csv": "lafan_csv"}
MOTION_SUFFIXES = (".npz", ".csv")


@lru_cache(maxsize=4)
def get_robot(name: str = "g1_29dof"):
    """The robot of ``conf/robot/<name>.yaml``, built once per process."""
    return default_robot(name)


def load_clip(path: str | Path, robot, fmt: str = "auto", fps: float | None = None) -> Motion:
    """A checked clip (joints in the robot's order, ≥ 3 frames); problems raise MotionFileError."""
    motion = load_motion(path, robot, fmt=fmt, fps=fps)
    motion.validate(min_frames=3)
    return motion


def check_output(inp: str | Path, out: str | Path) -> None:
    """Refuse to write over the input."""
    if Path(out).resolve() == Path(inp).resolve():
        raise KfaError(f"{out}: output path is the input file; choose another path (inputs are never modified)")


def _format_plugin(fmt: str):
    if fmt not in FORMATS:
        raise KfaError(f"unknown output format {fmt!r}; known: {sorted(FORMATS)}")
    return REGISTRY.get("motion_format", FORMATS[fmt]).obj


def written_fps(fmt: str) -> float | None:
    """The frame rate that format ``fmt`` (a key of FORMATS) always writes, resampling any other
    (its plugin's ``written_fps``; LAFAN CSV: 30 fps), or None when it writes the clip's own rate."""
    return getattr(_format_plugin(fmt), "written_fps", None)


def output_suffix(fmt: str) -> str:
    """File suffix of format ``fmt`` (a key of FORMATS): its plugin's first ``suffixes`` entry
    (``.csv`` for LAFAN CSV, ``.npz`` for the others)."""
    return _format_plugin(fmt).suffixes[0]


def write_clip(motion: Motion, path: str | Path, robot, fmt: str = "beyondmimic") -> None:
    """Write ``motion`` atomically with the format plugin ``fmt`` (a key of FORMATS)."""
    if fmt not in FORMATS:
        raise KfaError(f"{path}: unknown output format {fmt!r}; known: {sorted(FORMATS)}")
    save_motion(motion, path, FORMATS[fmt], robot)


def heights_for(robot, motion: Motion, params: HeightParams | None = None) -> GroundHeights:
    return ground_heights(robot, motion)


def fix_clip(robot, motion: Motion, params: HeightParams | None = None) -> HeightResult:
    params = params or HeightParams()
    return fix_height(motion, heights_for(robot, motion, params), params)


@dataclass
class ProcessOptions:
    """Options of ``process``: height correction, smoothing, output format and fps."""

    height: HeightParams = field(default_factory=HeightParams)
    smooth: SmoothParams = field(default_factory=SmoothParams)
    fmt: str = "beyondmimic"
    fps: float | None = None
    robot: str = "g1_29dof"


def process_clip(inp: str | Path, out: str | Path, opts: ProcessOptions) -> ClipQuality:
    """fix-height → smooth → write ``out``; returns the quality of the written clip (support
    frames: those that fix-height put on the floor).

    A format that writes a fixed rate (LAFAN CSV) gets the clip resampled to it first, so the
    limits are met on the frames written. Forward kinematics runs once on the input's poses and
    once on the smoothed ones; everything else shifts those poses with the root height.
    """
    check_output(inp, out)
    robot = get_robot(opts.robot)
    motion = load_clip(inp, robot, fps=written_fps(opts.fmt) or opts.fps)
    poses = body_poses(robot, motion)
    res = fix_height(motion, ground_heights(robot, motion, poses), opts.height)
    done = smooth_clip(res.motion, opts.smooth, robot, low_before=res.heights.lowest)
    after, heights = done.poses, done.heights
    if after is None:
        after = body_poses(robot, done.motion)
        heights = ground_heights(robot, done.motion, after)
    quality = smoothed_quality(res.heights.lowest, heights, poses.shifted(res.P_hat - res.P), after, motion.fps,
                               opts.smooth.support_tol, opts.height.contact)
    quality.notes += [m for m in [floor_trend_message(res)] if m]
    with reuse_poses(robot, done.motion, after):
        write_clip(done.motion, out, robot, opts.fmt)
    return quality


def classify_clip(path: str | Path, contact: ContactParams | None = None, robot_name: str = "g1_29dof",
                  fmt: str = "auto") -> Classification:
    robot = get_robot(robot_name)
    motion = load_clip(path, robot, fmt=fmt)
    return classify_heights(ground_heights(robot, motion), motion.fps, contact)


def stats_clip(path: str | Path, contact: ContactParams | None = None, robot_name: str = "g1_29dof",
               fmt: str = "auto") -> ClipStats:
    robot = get_robot(robot_name)
    motion = load_clip(path, robot, fmt=fmt)
    fk = forward_kinematics(robot, motion)
    label = classify_heights(ground_heights(robot, motion, fk), motion.fps, contact).label
    return clip_stats(motion, fk, label, str(path))


def find_motion_files(paths: list[str | Path]) -> list[Path]:
    """Files given directly, plus motion files (.npz, .csv) found recursively in directories
    (hidden files, e.g. temporary outputs, excluded), sorted."""
    out: list[Path] = []
    for p in map(Path, paths):
        if p.is_dir():
            out += sorted(f for f in p.rglob("*") if f.is_file() and f.suffix.lower() in MOTION_SUFFIXES
                          and not f.name.startswith("."))
        else:
            out.append(p)
    return out


__all__ = ["FORMATS", "ProcessOptions", "get_robot", "load_clip", "check_output", "written_fps", "output_suffix",
           "write_clip", "heights_for",
           "fix_clip", "process_clip", "classify_clip", "stats_clip", "find_motion_files"]
