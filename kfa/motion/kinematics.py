"""Forward kinematics of motions on kfa's robot model (MuJoCo ``mj_kinematics``).

One pass (:func:`body_poses`) runs ``mj_kinematics`` once per frame; body velocities follow from
the poses by finite differences (:func:`body_states`). :func:`reuse_poses` lends poses already
computed to later :func:`forward_kinematics` calls on the same clip (e.g. a file writer's).
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass
from typing import Iterator

import mujoco
import numpy as np

from kfa.geometry import angular_velocity_from_quats, quat_apply
from kfa.motion.motion import Motion


@dataclass
class BodyPoses:
    """Per-frame world poses of all bodies of the model (body 0 = world): pos (T, B, 3) m, quat
    (T, B, 4) wxyz."""

    pos: np.ndarray
    quat: np.ndarray

    def shifted(self, dz: np.ndarray) -> "BodyPoses":
        """Poses after adding ``dz`` (T,) m to the root height: every body moves up by dz."""
        pos = self.pos.copy()
        pos[..., 2] += np.asarray(dz, float)[:, None]
        return BodyPoses(pos, self.quat)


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


_LENT: list[tuple[mujoco.MjModel, float, np.ndarray, BodyPoses]] = []


def _qpos_for_model(model: mujoco.MjModel, qpos_adr: np.ndarray, motion: Motion) -> np.ndarray:
    q = np.zeros((motion.num_frames, model.nq))
    q[:, 0:3] = motion.root_pos
    q[:, 3:7] = motion.root_quat
    q[:, qpos_adr] = motion.joint_pos
    return q


def body_poses(robot, motion: Motion) -> BodyPoses:
    """World poses of every body of ``motion`` (joints already in the robot's order): one
    ``mj_kinematics`` per frame on ``robot.model``."""
    m = robot.model
    q = _qpos_for_model(m, robot.qpos_adr, motion)
    for model, fps, lent_q, lent in _LENT:
        if model is m and fps == motion.fps and np.array_equal(lent_q, q):
            return lent
    d = mujoco.MjData(m)
    T = motion.num_frames
    pos = np.empty((T, m.nbody, 3))
    quat = np.empty((T, m.nbody, 4))
    qpos, xpos, xquat = d.qpos, d.xpos, d.xquat  # views into d, fetched once (each fetch costs ~1 µs)
    for t in range(T):
        qpos[:] = q[t]
        mujoco.mj_kinematics(m, d)
        pos[t] = xpos
        quat[t] = xquat
    return BodyPoses(pos, quat)


def body_states(motion: Motion, poses: BodyPoses) -> BodyStates:
    """Body states of ``motion`` from its body poses: velocities by finite differences at its fps."""
    dt = 1.0 / motion.fps
    pos, quat = poses.pos, poses.quat
    lin_vel = np.gradient(pos, dt, axis=0) if pos.shape[0] > 1 else np.zeros_like(pos)
    return BodyStates(pos, quat, lin_vel, angular_velocity_from_quats(quat, dt), motion.joint_vel())


def forward_kinematics(robot, motion: Motion) -> BodyStates:
    """Body states of ``motion`` (joints already in the robot's order) by FK on ``robot.model``."""
    return body_states(motion, body_poses(robot, motion))


@contextmanager
def reuse_poses(robot, motion: Motion, poses: BodyPoses) -> Iterator[None]:
    """Within the block, :func:`body_poses` (and so :func:`forward_kinematics`) on exactly the
    poses of ``motion`` (same fps, root pose and joints, in the robot's order) returns ``poses``
    instead of running MuJoCo again."""
    entry = (robot.model, motion.fps, _qpos_for_model(robot.model, robot.qpos_adr, motion), poses)
    _LENT.append(entry)
    try:
        yield
    finally:
        _LENT.remove(entry)


def geom_lowest(robot, body_pos: np.ndarray, body_quat: np.ndarray, geoms: np.ndarray) -> np.ndarray:
    """(T, G) height (m, world z) of the lowest point of each geom in ``geoms``, from body poses
    (T, B, ·) of all model bodies. Spheres and capsules are exact; other primitives use their
    bounding sphere (rbound).

    Only world z is needed: with r = the third row of the body's rotation matrix, a body-frame
    vector v has world z = r·v, so the geom centre is at z_body + r·p_geom and the geom's axis at
    r·(R_geom e_z)."""
    m = robot.model
    b = m.geom_bodyid[geoms]
    q = body_quat[:, b]
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    rx, ry, rz = 2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)
    p = m.geom_pos[geoms]
    a = quat_apply(m.geom_quat[geoms], np.array([0.0, 0.0, 1.0]))
    centre_z = body_pos[:, b, 2] + rx * p[:, 0] + ry * p[:, 1] + rz * p[:, 2]
    axis_z = rx * a[:, 0] + ry * a[:, 1] + rz * a[:, 2]
    kind = m.geom_type[geoms]
    r, half = m.geom_size[geoms, 0], m.geom_size[geoms, 1]
    drop = np.where(kind == mujoco.mjtGeom.mjGEOM_CAPSULE, np.abs(axis_z) * half + r,
                    np.where(kind == mujoco.mjtGeom.mjGEOM_SPHERE, r, m.geom_rbound[geoms]))
    return centre_z - drop


def lowest_point(robot, motion: Motion, geoms: np.ndarray | None = None) -> np.ndarray:
    """(T,) height (m) of the lowest point of the robot's collision geometry in each frame."""
    p = body_poses(robot, motion)
    return geom_lowest(robot, p.pos, p.quat, robot.collision_geoms if geoms is None else geoms).min(axis=1)


__all__ = ["BodyPoses", "BodyStates", "body_poses", "body_states", "forward_kinematics", "reuse_poses", "geom_lowest",
           "lowest_point"]
