"""The reference motion at control rate, with body states for the tracked bodies (world frame)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kfa.geometry import quat_apply_inv
from kfa.motion.kinematics import forward_kinematics
from kfa.motion.motion import Motion


@dataclass
class Reference:
    """Arrays indexed by frame t (control steps). Bodies are the robot's tracked bodies.

    joint_pos/joint_vel: (T, J) rad, rad/s; body_pos: (T, B, 3) m; body_quat: (T, B, 4) wxyz;
    body_lin_vel/body_ang_vel: (T, B, 3) world frame; root_pos (T, 3), root_quat (T, 4),
    root_lin_vel (T, 3) world, root_ang_vel_b (T, 3) in the root frame (MuJoCo free-joint qvel).
    """

    motion: Motion
    joint_pos: np.ndarray
    joint_vel: np.ndarray
    body_pos: np.ndarray
    body_quat: np.ndarray
    body_lin_vel: np.ndarray
    body_ang_vel: np.ndarray
    root_pos: np.ndarray
    root_quat: np.ndarray
    root_lin_vel: np.ndarray
    root_ang_vel_b: np.ndarray

    @property
    def num_frames(self) -> int:
        return self.joint_pos.shape[0]

    def qpos(self, robot) -> np.ndarray:
        """(T, nq) MuJoCo qpos of the reference on ``robot`` (free joint, then the joints)."""
        q = np.zeros((self.num_frames, robot.model.nq))
        q[:, 0:3] = self.root_pos
        q[:, 3:7] = self.root_quat
        q[:, robot.qpos_adr] = self.joint_pos
        return q

    @classmethod
    def build(cls, robot, motion: Motion, control_dt: float) -> "Reference":
        """Reorder to the robot, resample to 1/control_dt and run FK once for the whole clip.
        Joint velocities are the motion's recorded ones where it carries them for exactly these
        frames (``meta["joint_vel"]``, e.g. a reference baked into a released policy, whose
        default-pose padding interpolates velocities too), else central finite differences."""
        recorded = recorded_joint_vel(robot, motion, control_dt)
        motion = motion.reorder(robot.joint_names).resample(1.0 / control_dt)
        fk = forward_kinematics(robot, motion)
        ids = robot.body_ids(robot.cfg.tracked_bodies)
        root = robot.body_id(robot.cfg.root_body)
        return cls(
            motion=motion,
            joint_pos=motion.joint_pos,
            joint_vel=fk.joint_vel if recorded is None else recorded,
            body_pos=fk.pos[:, ids],
            body_quat=fk.quat[:, ids],
            body_lin_vel=fk.lin_vel[:, ids],
            body_ang_vel=fk.ang_vel[:, ids],
            root_pos=motion.root_pos,
            root_quat=motion.root_quat,
            root_lin_vel=fk.lin_vel[:, root],
            root_ang_vel_b=quat_apply_inv(motion.root_quat, fk.ang_vel[:, root]),
        )


def recorded_joint_vel(robot, motion: Motion, control_dt: float) -> np.ndarray | None:
    """``motion.meta["joint_vel"]`` (T, J) rad/s when it is in the robot's joint order, one row per
    frame, at the control rate; None otherwise (resampling or padding would invalidate it)."""
    vel = motion.meta.get("joint_vel")
    if vel is None or list(motion.joint_names) != list(robot.joint_names) or abs(motion.fps * control_dt - 1.0) > 1e-9:
        return None
    vel = np.asarray(vel, dtype=float)
    return vel if vel.shape == motion.joint_pos.shape and np.isfinite(vel).all() else None
