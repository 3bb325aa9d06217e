"""Root (pelvis) linear velocity in the root frame (3, m/s)."""

import numpy as np

from kfa.geometry import quat_apply_inv
from kfa.registry import register


@register("observation", "base_lin_vel")
def base_lin_vel(state, p: None) -> np.ndarray:
    r = state.root
    return quat_apply_inv(state.body_quat_w[:, r], state.body_lin_vel_w[:, r])
