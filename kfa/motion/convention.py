"""Quaternion-convention check by forward kinematics: files disagree on wxyz vs xyzw."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from kfa.errors import MotionFileError
from kfa.geometry import quat_apply
from kfa.motion.kinematics import body_poses
from kfa.motion.motion import Motion

G1_JOINT_ORDER = [
    "left_hip_pitch_joint", "left_hip_roll_joint", "left_hip_yaw_joint", "left_knee_joint",
    "left_ankle_pitch_joint", "left_ankle_roll_joint",
    "right_hip_pitch_joint", "right_hip_roll_joint", "right_hip_yaw_joint", "right_knee_joint",
    "right_ankle_pitch_joint", "right_ankle_roll_joint",
    "waist_yaw_joint", "waist_roll_joint", "waist_pitch_joint",
    "left_shoulder_pitch_joint", "left_shoulder_roll_joint", "left_shoulder_yaw_joint", "left_elbow_joint",
    "left_wrist_roll_joint", "left_wrist_pitch_joint", "left_wrist_yaw_joint",
    "right_shoulder_pitch_joint", "right_shoulder_roll_joint", "right_shoulder_yaw_joint", "right_elbow_joint",
    "right_wrist_roll_joint", "right_wrist_pitch_joint", "right_wrist_yaw_joint",
]


def xyzw_to_wxyz(q: np.ndarray) -> np.ndarray:
    return q[..., [3, 0, 1, 2]]


def wxyz_to_xyzw(q: np.ndarray) -> np.ndarray:
    return q[..., [1, 2, 3, 0]]


def _fk_error(robot, motion: Motion, body_names: list[str], body_pos: np.ndarray) -> float:
    names = [n for n in body_names if n in robot.body_names and n != "world"]
    if not names:
        raise MotionFileError(f"{motion.source}: none of the file's bodies exist on the robot")
    cols = [body_names.index(n) for n in names]
    ids = robot.body_ids(names)
    step = max(1, motion.num_frames // 50)
    sub = replace(motion, root_pos=motion.root_pos[::step], root_quat=motion.root_quat[::step],
                  joint_pos=motion.joint_pos[::step])
    fk = body_poses(robot, sub.reorder(robot.joint_names))
    return float(np.mean(np.linalg.norm(fk.pos[:, ids] - body_pos[::step][:, cols], axis=-1)))


def _in_order(motion: Motion, order: str) -> Motion:
    return replace(motion, meta={**motion.meta, "root_quat_order_in_file": order})


def resolve_root_convention(robot, motion: Motion, declared: str, body_names=None, body_pos=None,
                            tol: float = 0.02) -> Motion:
    """Return ``motion`` with its root quaternion in wxyz, checked by FK.

    ``declared`` is the order of the file's quaternion columns ("wxyz" or "xyzw"); ``motion``
    holds them already converted from it to wxyz. The other candidate is the same columns read in
    the other order. With body positions from the file, both orders are tried and the one whose FK
    reproduces the stored bodies (mean error < ``tol`` m) wins. Without them, the order that keeps
    the torso upright on average wins unless the declared order is at least as plausible.
    ``meta["root_quat_order_in_file"]`` records the order used.
    """
    if declared not in ("wxyz", "xyzw"):
        raise ValueError(f"declared must be 'wxyz' or 'xyzw', got {declared!r}")
    flipped = "xyzw" if declared == "wxyz" else "wxyz"
    columns = motion.root_quat if declared == "wxyz" else wxyz_to_xyzw(motion.root_quat)
    other = replace(motion, root_quat=xyzw_to_wxyz(columns) if flipped == "xyzw" else columns)
    if robot is None:
        return _in_order(motion, declared)
    if body_pos is not None:
        e_decl = _fk_error(robot, motion, body_names, body_pos)
        if e_decl <= tol:
            return _in_order(motion, declared)
        e_other = _fk_error(robot, other, body_names, body_pos)
        if e_other <= tol:
            return _in_order(other, flipped)
        raise MotionFileError(f"{motion.source}: stored body positions disagree with forward kinematics on {robot.cfg.name} "
                              f"(mean error {min(e_decl, e_other):.3f} m with either quaternion order); wrong robot or corrupt file")
    up = lambda m: float(np.mean(quat_apply(m.root_quat, np.array([0.0, 0.0, 1.0]))[:, 2]))  # noqa: E731
    if up(other) > up(motion) + 0.5:
        return _in_order(other, flipped)
    return _in_order(motion, declared)
