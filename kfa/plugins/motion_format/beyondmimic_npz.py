"""BeyondMimic / holosoma ``.npz``: ``fps``, ``joint_pos`` (T, 7+J) (= qpos), ``joint_vel``
(T, 6+J), ``body_pos_w``, ``body_quat_w``, ``body_lin_vel_w``, ``body_ang_vel_w`` (T, B, ·),
``joint_names`` (J,), ``body_names`` (B,). Body sets differ between producers: kfa recomputes
body states by forward kinematics and uses the stored ones only to check the quaternion order."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from kfa.errors import MotionFileError
from kfa.motion.convention import resolve_root_convention
from kfa.motion.io import read_npz, require, scalar_fps
from kfa.motion.kinematics import forward_kinematics
from kfa.motion.motion import Motion
from kfa.registry import register

KEYS = ["fps", "joint_pos", "joint_names", "body_pos_w", "body_quat_w", "body_names"]


@register("motion_format", "beyondmimic")
class BeyondMimicNpz:
    suffixes = (".npz",)
    signature = "fps + joint_pos + body_pos_w + joint_names + body_names"

    @staticmethod
    def detect(arrays: dict) -> bool:
        return "joint_pos" in arrays and "body_pos_w" in arrays

    @staticmethod
    def load(path: Path, robot=None) -> Motion:
        a = read_npz(path)
        require(a, KEYS, path)
        q = np.asarray(a["joint_pos"], dtype=float)
        names = [str(n) for n in a["joint_names"]]
        bodies = [str(n) for n in a["body_names"]]
        if q.ndim != 2 or q.shape[1] != 7 + len(names):
            raise MotionFileError(f"{path}: joint_pos has shape {q.shape}, expected (T, 7 + {len(names)} joints)")
        bp = np.asarray(a["body_pos_w"], dtype=float)
        if bp.shape != (q.shape[0], len(bodies), 3):
            raise MotionFileError(f"{path}: body_pos_w has shape {bp.shape}, expected ({q.shape[0]}, {len(bodies)}, 3)")
        m = Motion(scalar_fps(a["fps"], path), q[:, :3], q[:, 3:7], q[:, 7:], names, source=str(path))
        return resolve_root_convention(robot, m, "wxyz", bodies, bp)

    @staticmethod
    def save(motion: Motion, path: Path, robot=None) -> None:
        if robot is None:
            raise MotionFileError(f"{path}: writing the BeyondMimic layout needs the robot (body states come from FK)")
        motion = motion.reorder(robot.joint_names)
        fk = forward_kinematics(robot, motion)
        root_lin = fk.lin_vel[:, robot.body_id(robot.cfg.root_body)]
        root_ang = fk.ang_vel[:, robot.body_id(robot.cfg.root_body)]
        np.savez(
            path,
            fps=np.array([motion.fps]),
            joint_pos=motion.qpos(),
            joint_vel=np.concatenate([root_lin, root_ang, fk.joint_vel], axis=1),
            body_pos_w=fk.pos[:, 1:], body_quat_w=fk.quat[:, 1:],
            body_lin_vel_w=fk.lin_vel[:, 1:], body_ang_vel_w=fk.ang_vel[:, 1:],
            joint_names=np.array(motion.joint_names), body_names=np.array(robot.body_names[1:]),
        )
