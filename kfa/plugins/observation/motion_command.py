"""Reference joint positions and velocities at the current frame (2J): BeyondMimic's command."""

import numpy as np

from kfa.registry import register
from kfa.xp import namespace


@register("observation", "motion_command")
def motion_command(state, p: None) -> np.ndarray:
    xp = namespace(state.joint_pos)
    return xp.concat([state.ref_joint_pos, state.ref_joint_vel], axis=-1)
