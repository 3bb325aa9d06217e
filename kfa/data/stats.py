"""Dataset statistics of the paper's Table 2 (method.md §1.4).

Per clip (body states recomputed by forward kinematics on kfa's model, all bodies but the world,
world frame): signed mean of the joint velocities (rad/s) over frames × joints, signed mean of
body linear (m/s) and angular (rad/s) velocities over frames × bodies × xyz (what the paper
reports), and the mean magnitudes (|q̇|, ‖v‖, ‖ω‖). A group's row is the mean over its clips.
"""

from __future__ import annotations

import csv
import io
from dataclasses import asdict, dataclass, fields
from pathlib import Path

import numpy as np

from kfa.files import atomic_write
from kfa.motion.kinematics import BodyStates
from kfa.motion.motion import Motion

COLUMNS = ("fps", "joint_vel", "body_lin_vel", "body_ang_vel", "joint_vel_abs", "body_lin_vel_abs",
           "body_ang_vel_abs", "frames")
GROUPS = ("Ground", "Jump", "All")


@dataclass
class ClipStats:
    file: str
    label: str
    fps: float
    frames: int
    joint_vel: float
    body_lin_vel: float
    body_ang_vel: float
    joint_vel_abs: float
    body_lin_vel_abs: float
    body_ang_vel_abs: float


def clip_stats(motion: Motion, fk: BodyStates, label: str, file: str = "") -> ClipStats:
    """Table-2 statistics of one clip from its forward kinematics ``fk``."""
    lin, ang = fk.lin_vel[:, 1:], fk.ang_vel[:, 1:]
    return ClipStats(
        file=file or motion.source, label=label, fps=float(motion.fps), frames=motion.num_frames,
        joint_vel=float(fk.joint_vel.mean()), body_lin_vel=float(lin.mean()), body_ang_vel=float(ang.mean()),
        joint_vel_abs=float(np.abs(fk.joint_vel).mean()),
        body_lin_vel_abs=float(np.linalg.norm(lin, axis=-1).mean()),
        body_ang_vel_abs=float(np.linalg.norm(ang, axis=-1).mean()),
    )


def group_table(clips: list[ClipStats]) -> list[dict]:
    """One row per non-empty group (Ground, Jump, All): clip count and the mean of each column."""
    rows = []
    for group in GROUPS:
        members = [c for c in clips if group == "All" or c.label == group]
        if not members:
            continue
        row = {"group": group, "clips": len(members)}
        row.update({k: float(np.mean([getattr(c, k) for c in members])) for k in COLUMNS})
        rows.append(row)
    return rows


def markdown(rows: list[dict]) -> str:
    head = ["group", "clips", "FPS", "Joint Vel.", "Body Lin. Vel.", "Body Ang. Vel.",
            "mean abs Joint Vel.", "mean norm Body Lin. Vel.", "mean norm Body Ang. Vel.", "Frames"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        vals = [r["group"], str(r["clips"]), f"{r['fps']:.1f}"] + [f"{r[k]:.5f}" for k in COLUMNS[1:7]] + [f"{r['frames']:.2f}"]
        lines.append("| " + " | ".join(vals) + " |")
    return "\n".join(lines)


def to_csv(rows: list[dict]) -> str:
    buf = io.StringIO()
    if rows:
        w = csv.DictWriter(buf, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return buf.getvalue()


def clips_csv(clips: list[ClipStats]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=[f.name for f in fields(ClipStats)])
    w.writeheader()
    w.writerows(asdict(c) for c in clips)
    return buf.getvalue()


def write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically."""
    atomic_write(Path(path), lambda tmp: tmp.write_text(text))


__all__ = ["COLUMNS", "GROUPS", "ClipStats", "clip_stats", "group_table", "markdown", "to_csv", "clips_csv", "write_text"]
