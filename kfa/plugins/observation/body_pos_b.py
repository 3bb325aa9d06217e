"""Tracked robot body positions in the robot anchor's frame (3B, m) — a critic term."""

import numpy as np

from kfa.geometry import quat_apply_inv
from kfa.registry import register
from kfa.xp import namespace


@register("observation", "body_pos_b")
def body_pos_b(state, p: None) -> np.ndarray:
    xp = namespace(state.joint_pos)
    a = state.anchor
    q = xp.broadcast_to(state.body_quat_w[:, a:a + 1], tuple(state.body_quat_w.shape))
    return quat_apply_inv(q, state.body_pos_w - state.body_pos_w[:, a:a + 1]).reshape(state.num_envs, -1)
