"""Default-pose padding of a clip (holosoma's whole-body-tracking motion command, used by the
KungFuAthlete authors): the clip is extended by ``before_s`` seconds that move from the robot's
default standing pose to the clip's first frame, and by ``after_s`` seconds from its last frame
back to the default pose.

In a pad, the joints move linearly from the default angles, the root height linearly from
``robot.default_root_height``, the root orientation by slerp from the boundary frame's heading
(upright) to the boundary frame's orientation, and the root's xy stays at the boundary frame's xy.
The pad's outer end is exactly the default pose and the clip's own boundary frame is not repeated:
round(s · fps) new frames. Body states follow from the padded joints by forward kinematics, so the
padded frames are kinematically consistent (holosoma interpolates each body's world pose instead).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from kfa.geometry import slerp, yaw_quat
from kfa.motion.motion import Motion


def _pad(robot, frame_pos: np.ndarray, frame_quat: np.ndarray, frame_joints: np.ndarray,
         alphas: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Frames at ``alphas`` (0: the default pose, 1: the boundary frame) between the robot's
    default pose, standing upright under the boundary frame's root xy and heading, and that frame."""
    a = alphas[:, None]
    default_pos = np.array([frame_pos[0], frame_pos[1], robot.cfg.default_root_height])
    pos = (1 - a) * default_pos + a * frame_pos
    upright = yaw_quat(frame_quat)
    quat = slerp(np.broadcast_to(upright, (len(alphas), 4)), np.broadcast_to(frame_quat, (len(alphas), 4)), alphas)
    joints = (1 - a) * robot.default_joint_pos + a * frame_joints
    return pos, quat, joints


def pad_default_pose(motion: Motion, robot, before_s: float = 0.0, after_s: float = 0.0) -> Motion:
    """``motion`` (any joint order; returned in the robot's) with default-pose pads of
    ``before_s`` and ``after_s`` seconds (module doc); 0 s adds nothing."""
    if before_s < 0 or after_s < 0:
        raise ValueError(f"default-pose padding must be >= 0 s, got {before_s} and {after_s}")
    m = motion.reorder(robot.joint_names)
    n_before, n_after = int(round(before_s * m.fps)), int(round(after_s * m.fps))
    if n_before == 0 and n_after == 0:
        return m
    parts_pos, parts_quat, parts_joints = [], [], []
    if n_before:
        p, q, j = _pad(robot, m.root_pos[0], m.root_quat[0], m.joint_pos[0], np.arange(n_before) / n_before)
        parts_pos.append(p), parts_quat.append(q), parts_joints.append(j)
    parts_pos.append(m.root_pos), parts_quat.append(m.root_quat), parts_joints.append(m.joint_pos)
    if n_after:
        p, q, j = _pad(robot, m.root_pos[-1], m.root_quat[-1], m.joint_pos[-1],
                       1.0 - np.arange(1, n_after + 1) / n_after)
        parts_pos.append(p), parts_quat.append(q), parts_joints.append(j)
    meta = {**m.meta, "default_pose_padding_s": [n_before / m.fps, n_after / m.fps]}
    return replace(m, root_pos=np.concatenate(parts_pos), root_quat=np.concatenate(parts_quat),
                   joint_pos=np.concatenate(parts_joints), meta=meta)


__all__ = ["pad_default_pose"]
