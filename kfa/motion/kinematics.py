"""Forward kinematics of motions on kfa's robot model (MuJoCo ``mj_kinematics``)."""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from kfa.geometry import angular_velocity_from_quats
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


def lowest_point(robot, motion: Motion, geoms: np.ndarray | None = None) -> np.ndarray:
    """(T,) height (m) of the lowest point of the robot's collision geometry in each frame.

    Spheres and capsules are exact; other primitives use their bounding sphere (rbound).
    """
    m = robot.model
    d = mujoco.MjData(m)
    geoms = robot.collision_geoms if geoms is None else geoms
    q = _qpos_for_model(m, robot.qpos_adr, motion)
    out = np.empty(motion.num_frames)
    caps = m.geom_type[geoms] == mujoco.mjtGeom.mjGEOM_CAPSULE
    sph = m.geom_type[geoms] == mujoco.mjtGeom.mjGEOM_SPHERE
    r = m.geom_size[geoms, 0]
    half = m.geom_size[geoms, 1]
    rb = m.geom_rbound[geoms]
    for t in range(motion.num_frames):
        d.qpos[:] = q[t]
        mujoco.mj_kinematics(m, d)
        c = d.geom_xpos[geoms, 2]
        axis_z = d.geom_xmat[geoms, 8]  # z component of the capsule axis (local z)
        z = np.where(caps, c - np.abs(axis_z) * half - r, np.where(sph, c - r, c - rb))
        out[t] = z.min()
    return out


__all__ = ["BodyStates", "forward_kinematics", "lowest_point"]
