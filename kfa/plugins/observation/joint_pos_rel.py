"""Joint positions minus the default pose (J, rad)."""

import numpy as np

from kfa.registry import register


@register("observation", "joint_pos_rel")
def joint_pos_rel(state, p: None) -> np.ndarray:
    return state.joint_pos - state.default_joint_pos
