"""Forward kinematics of motions on kfa's robot model (MuJoCo ``mj_kinematics``)."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from kfa.geometry import angular_velocity_from_quats, quat_apply, quat_mul
from kfa.motion.motion import Motion


@dataclass
class BodyStates:
    """Per-frame body states in the world frame for all bodies of the model (body 0 = world).

    pos: (T, B, 3) m; quat: (T, B, 4) wxyz; lin_vel, ang_vel: (T, B, 3) m/s, rad/s (world frame,
    finite differences at the motion's fps); joint_vel: (T, J) rad/s.
    """

    pos: np.ndarray
    quat: np.ndarray
    lin_vel: np.ndarray
    ang_vel: np.ndarray
    joint_vel: np.ndarray


def _qpos_for_model(model: mujoco.MjModel, qpos_adr: np.ndarray, motion: Motion) -> np.ndarray:
    q = np.zeros((motion.num_frames, model.nq))
    q[:, 0:3] = motion.root_pos
    q[:, 3:7] = motion.root_quat
    q[:, qpos_adr] = motion.joint_pos
    return q


def forward_kinematics(robot, motion: Motion) -> BodyStates:
    """Body poses of ``motion`` (joints already in the robot's order) by FK on ``robot.model``."""
    m = robot.model
    d = mujoco.MjData(m)
    q = _qpos_for_model(m, robot.qpos_adr, motion)
    T = motion.num_frames
    pos = np.empty((T, m.nbody, 3))
    quat = np.empty((T, m.nbody, 4))
    for t in range(T):
        d.qpos[:] = q[t]
        mujoco.mj_kinematics(m, d)
        pos[t] = d.xpos
        quat[t] = d.xquat
    dt = 1.0 / motion.fps
    lin_vel = np.gradient(pos, dt, axis=0) if T > 1 else np.zeros_like(pos)
    ang_vel = angular_velocity_from_quats(quat, dt)
    return BodyStates(pos, quat, lin_vel, ang_vel, motion.joint_vel())


def geom_lowest(robot, body_pos: np.ndarray, body_quat: np.ndarray, geoms: np.ndarray) -> np.ndarray:
    """(T, G) height (m, world z) of the lowest point of each geom in ``geoms``, from body poses
    (T, B, ·) of all model bodies. Spheres and capsules are exact; other primitives use their
    bounding sphere (rbound)."""
    m = robot.model
    b = m.geom_bodyid[geoms]
    q = body_quat[:, b]
    centre_z = body_pos[:, b, 2] + quat_apply(q, m.geom_pos[geoms])[..., 2]
    axis_z = quat_apply(quat_mul(q, m.geom_quat[geoms]), np.array([0.0, 0.0, 1.0]))[..., 2]
    kind = m.geom_type[geoms]
    r, half = m.geom_size[geoms, 0], m.geom_size[geoms, 1]
    drop = np.where(kind == mujoco.mjtGeom.mjGEOM_CAPSULE, np.abs(axis_z) * half + r,
                    np.where(kind == mujoco.mjtGeom.mjGEOM_SPHERE, r, m.geom_rbound[geoms]))
    return centre_z - drop


def lowest_point(robot, motion: Motion, geoms: np.ndarray | None = None) -> np.ndarray:
    """(T,) height (m) of the lowest point of the robot's collision geometry in each frame."""
    fk = forward_kinematics(robot, motion)
    return geom_lowest(robot, fk.pos, fk.quat, robot.collision_geoms if geoms is None else geoms).min(axis=1)


__all__ = ["BodyStates", "forward_kinematics", "geom_lowest", "lowest_point"]
