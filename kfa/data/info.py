"""``info``: what a motion file holds and how it sits on the floor."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np

from kfa.data.classify import ContactParams, classify_heights
from kfa.data.pipeline import load_clip
from kfa.data.quality import standalone_quality
from kfa.data.smoothing import SmoothParams, smooth
from kfa.motion.ground import ground_heights
from kfa.motion.io import detect_format, read_npz, resolve_motion_path


def file_names(path: Path) -> tuple[list[str] | None, list[str] | None]:
    """Joint and body names stored in the file (None when it stores none)."""
    if path.suffix.lower() != ".npz":
        return None, None
    arrays = read_npz(path)
    get = lambda k: [str(n) for n in arrays[k]] if k in arrays else None  # noqa: E731
    return get("joint_names"), get("body_names")


def clip_info(path: str | Path, robot, fmt: str = "auto", contact: ContactParams | None = None) -> dict:
    """Summary of one file: format, fps, frames, duration (s), names, root height and lowest
    collision point ranges (m, world z), Ground/Jump class, and its quality as it is: support-frame
    height error and penetration (m), and how many frames kfa's default smoothing would move by
    more than 1 cm (a measure of jitter). ``path`` may name a shipped motion (``default``)."""
    path = resolve_motion_path(path)
    name = detect_format(path) if fmt == "auto" else fmt
    motion = load_clip(path, robot, fmt=name)
    joints, bodies = file_names(path)
    h = ground_heights(robot, motion)
    c = classify_heights(h, motion.fps, contact)
    z = motion.root_pos[:, 2]
    q = standalone_quality(robot, motion, smooth(motion, SmoothParams(), robot), contact)
    return {
        "file": str(path), "format": name, "fps": motion.fps, "frames": motion.num_frames,
        "duration": motion.duration, "joint_names": joints, "body_names": bodies,
        "root_quat_order_in_file": motion.meta.get("root_quat_order_in_file", "wxyz"),
        "root_height": (float(z.min()), float(z.max())),
        "lowest_point": (float(h.lowest.min()), float(h.lowest.max())),
        "class": c.label, "airborne_frames": c.airborne_frames, "longest_flight": c.longest_flight,
        "support_error": q.support_error, "penetration": q.penetration, "smoothing_moved_frames": q.moved_frames,
        "problems": q.problems(),
    }


def format_info(info: dict, all_names: bool = False) -> str:
    """Human-readable ``info``; names are abbreviated unless ``all_names`` (then wrapped)."""

    def names(v, default):
        if v is None:
            return default
        if all_names:
            return f"{len(v)}\n" + textwrap.fill(", ".join(v), width=100, initial_indent=" " * 15, subsequent_indent=" " * 15)
        shown = ", ".join(v) if len(v) <= 4 else f"{', '.join(v[:3])}, …, {v[-1]} (--names lists all)"
        return f"{len(v)}: {shown}"

    lo, hi = info["root_height"]
    llo, lhi = info["lowest_point"]
    return "\n".join([
        f"file:          {info['file']}",
        f"format:        {info['format']} (root quaternion in file: {info['root_quat_order_in_file']})",
        f"fps:           {info['fps']:g}",
        f"frames:        {info['frames']}",
        f"duration:      {info['duration']:.3f} s",
        f"joints:        {names(info['joint_names'], 'none stored (G1 order)')}",
        f"bodies:        {names(info['body_names'], 'none stored')}",
        f"root height:   {lo:.4f} .. {hi:.4f} m",
        f"lowest point:  {llo:.4f} .. {lhi:.4f} m (collision geometry)",
        f"class:         {info['class']} ({info['airborne_frames']} airborne frames, "
        f"longest flight {info['longest_flight']:.2f} s)",
        f"support:       {1e3 * info['support_error']:.1f} mm max height error of the support frames (limit 5 mm)",
        f"penetration:   {1e3 * info['penetration']:.1f} mm (limit 1 mm)",
        f"jitter:        {info['smoothing_moved_frames']} frame(s) that default smoothing would move > 1 cm",
        f"quality:       {'; '.join(info['problems']) or 'within the limits'}",
    ])


def jsonable(info: dict) -> dict:
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in info.items() if not isinstance(v, np.ndarray)}


__all__ = ["clip_info", "format_info", "file_names", "jsonable"]
