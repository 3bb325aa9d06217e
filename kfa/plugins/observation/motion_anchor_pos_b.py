"""Reference anchor position in the robot anchor's frame (3, m)."""

import numpy as np

from kfa.geometry import quat_apply_inv
from kfa.registry import register


@register("observation", "motion_anchor_pos_b")
def motion_anchor_pos_b(state, p: None) -> np.ndarray:
    a = state.anchor
    return quat_apply_inv(state.body_quat_w[:, a], state.ref_body_pos_w[:, a] - state.body_pos_w[:, a])
