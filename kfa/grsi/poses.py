"""Static checks and fixes of robot poses: lowest collision point, self-penetration, re-grounding.

Poses are full qpos rows (N, nq): root xyz (m, world z up), root quaternion wxyz, joints in the
robot's joint order at ``robot.qpos_adr``.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from kfa.motion.kinematics import geom_lowest


@dataclass
class PoseReport:
    """lowest: (N,) m, world height of the lowest point of the collision geometry;
    self_penetration: (N,) m, depth of the deepest robot–robot contact (0 when none touch);
    body_pos, body_quat: (N, B, 3), (N, B, 4) world poses of all model bodies (wxyz)."""

    lowest: np.ndarray
    self_penetration: np.ndarray
    body_pos: np.ndarray
    body_quat: np.ndarray


def inspect_poses(robot, qpos: np.ndarray) -> PoseReport:
    """Forward kinematics and collision detection of each pose on ``robot.model`` (one
    ``mj_kinematics`` + ``mj_collision`` per pose, ≈ 10 µs; used outside the stepping loop)."""
    m = robot.model
    d = mujoco.MjData(m)
    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, robot.cfg.floor_geom)
    n = len(qpos)
    pos = np.empty((n, m.nbody, 3))
    quat = np.empty((n, m.nbody, 4))
    pen = np.zeros(n)
    for i in range(n):
        d.qpos[:] = qpos[i]
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)
        pos[i] = d.xpos
        quat[i] = d.xquat
        if d.ncon:
            geoms = d.contact.geom[: d.ncon]
            own = (geoms != floor).all(axis=1)
            if own.any():
                pen[i] = max(0.0, -float(d.contact.dist[: d.ncon][own].min()))
    lowest = geom_lowest(robot, pos, quat, robot.collision_geoms).min(axis=1)
    return PoseReport(lowest, pen, pos, quat)


def clip_to_limits(robot, qpos: np.ndarray) -> np.ndarray:
    """Copy of ``qpos`` with joints clipped into ``robot.joint_range`` and unit root quaternions."""
    q = qpos.copy()
    lo, hi = robot.joint_range[:, 0], robot.joint_range[:, 1]
    q[:, robot.qpos_adr] = np.clip(q[:, robot.qpos_adr], lo, hi)
    q[:, 3:7] /= np.linalg.norm(q[:, 3:7], axis=1, keepdims=True)
    return q


@dataclass
class Grounded:
    """qpos: (N, nq) joints clipped into the limits, root xy = 0, root z such that the lowest
    collision point is at z = 0; sink: (N,) m the lowest point was below the floor before
    (negative: above); self_penetration: (N,) m as in :class:`PoseReport`."""

    qpos: np.ndarray
    sink: np.ndarray
    self_penetration: np.ndarray


def ground(robot, qpos: np.ndarray) -> Grounded:
    """Clip joints into their limits, move the root to xy = 0 and shift it vertically until the
    lowest collision point touches the floor (z = 0). Orientation (yaw included) is kept."""
    q = clip_to_limits(robot, qpos)
    q[:, 0:2] = 0.0
    rep = inspect_poses(robot, q)
    q[:, 2] -= rep.lowest
    return Grounded(q, -rep.lowest, rep.self_penetration)
