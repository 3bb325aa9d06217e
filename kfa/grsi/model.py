"""The zero-torque copy of the robot model that GRSI drops, its floor-friction variants, and a
hash that identifies the compiled model."""

from __future__ import annotations

import copy
import hashlib

import mujoco
import numpy as np


def zero_torque_model(robot) -> mujoco.MjModel:
    """A copy of ``robot.model`` whose actuators apply no force whatever the control: gain and
    bias parameters are zero (the position servos' kp and kv included). Passive joint properties
    (armature as configured by kfa, frictionloss, damping, limits) stay as they are. A diverging
    simulation surfaces as NaN instead of MuJoCo's silent reset to qpos0."""
    m = copy.deepcopy(robot.model)
    m.actuator_gainprm[:] = 0.0
    m.actuator_biasprm[:] = 0.0
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
    return m


def friction_levels(lo: float, hi: float, n: int) -> np.ndarray:
    """(n,) centres of n equal bins of [lo, hi]."""
    return lo + (np.arange(n) + 0.5) * (hi - lo) / n


def with_floor_friction(model: mujoco.MjModel, floor_geom: str, mu: float) -> mujoco.MjModel:
    """A copy of ``model`` whose floor contacts all use sliding friction ``mu``: the floor geom gets
    ``mu`` and a higher priority than every robot geom (so MuJoCo takes the floor's friction
    instead of the larger of the two), and the explicit foot–floor pairs get ``mu`` too.
    Torsional and rolling friction, and self-contacts, are unchanged."""
    m = copy.deepcopy(model)
    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, floor_geom)
    m.geom_friction[floor, 0] = mu
    m.geom_priority[floor] = int(m.geom_priority.max()) + 1
    if m.npair:
        on_floor = (m.pair_geom1 == floor) | (m.pair_geom2 == floor)
        m.pair_friction[on_floor, 0:2] = mu
    return m


def model_hash(model: mujoco.MjModel) -> str:
    """sha256 (hex) of ``mj_saveModel`` bytes: changes with any compiled value (geometry, masses,
    armature, gains, options) and with the MuJoCo version's binary layout."""
    buf = np.zeros(mujoco.mj_sizeModel(model), dtype=np.uint8)
    mujoco.mj_saveModel(model, None, buf)
    return hashlib.sha256(buf.tobytes()).hexdigest()
