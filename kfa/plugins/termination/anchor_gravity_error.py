"""|(R̂ᵀg)_z − (Rᵀg)_z| > threshold: the anchor's tilt differs from the reference's (method.md §6)."""

from dataclasses import dataclass

import numpy as np

from kfa.geometry import quat_apply_inv
from kfa.ranges import ranged
from kfa.registry import register
from kfa.xp import namespace

GRAVITY_DIR = np.array([0.0, 0.0, -1.0])


@dataclass
class Params:
    threshold: float = ranged(0.8, gt=0)


def gravity_z_difference(state) -> np.ndarray:
    """(N,) |(R̂ᵀg)_z − (Rᵀg)_z| of the anchor (gravity expressed in the anchor frame)."""
    xp = namespace(state.joint_pos)
    a = state.anchor
    g_ref = quat_apply_inv(state.ref_body_quat_w[:, a], GRAVITY_DIR)
    g_rob = quat_apply_inv(state.body_quat_w[:, a], GRAVITY_DIR)
    return xp.abs(g_ref[:, 2] - g_rob[:, 2])


@register("termination", "anchor_gravity_error", params=Params)
def anchor_gravity_error(state, p: Params) -> np.ndarray:
    return gravity_z_difference(state) > p.threshold
