"""Joint velocities (J, rad/s)."""

import numpy as np

from kfa.registry import register


@register("observation", "joint_vel")
def joint_vel(state, p: None) -> np.ndarray:
    return state.joint_vel
