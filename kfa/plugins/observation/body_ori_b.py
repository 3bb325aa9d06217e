"""Tracked robot body orientations in the robot anchor's frame, 6-d encoding (6B) — a critic term."""

import numpy as np

from kfa.geometry import mat_first_two_columns, quat_conj, quat_mul
from kfa.registry import register
from kfa.xp import namespace


@register("observation", "body_ori_b")
def body_ori_b(state, p: None) -> np.ndarray:
    xp = namespace(state.joint_pos)
    a = state.anchor
    q = xp.broadcast_to(quat_conj(state.body_quat_w[:, a:a + 1]), tuple(state.body_quat_w.shape))
    return mat_first_two_columns(quat_mul(q, state.body_quat_w)).reshape(state.num_envs, -1)
