"""Tracked robot body positions in the robot anchor's frame (3B, m) — a critic term."""

import numpy as np

from kfa.geometry import quat_apply_inv
from kfa.registry import register


@register("observation", "body_pos_b")
def body_pos_b(state, p: None) -> np.ndarray:
    a = state.anchor
    q = np.broadcast_to(state.body_quat_w[:, a:a + 1], state.body_quat_w.shape)
    return quat_apply_inv(q, state.body_pos_w - state.body_pos_w[:, a:a + 1]).reshape(state.num_envs, -1)
