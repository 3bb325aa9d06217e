"""Reference anchor orientation relative to the robot anchor, R(q)ᵀR(q̂), as its first two
columns (6)."""

import numpy as np

from kfa.geometry import mat_first_two_columns, quat_conj, quat_mul
from kfa.registry import register


@register("observation", "motion_anchor_ori_b")
def motion_anchor_ori_b(state, p: None) -> np.ndarray:
    a = state.anchor
    return mat_first_two_columns(quat_mul(quat_conj(state.body_quat_w[:, a]), state.ref_body_quat_w[:, a]))
