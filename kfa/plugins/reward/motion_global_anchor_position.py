"""exp(−‖p̂_anchor − p_anchor‖² / σ²), world frame (BeyondMimic)."""

from dataclasses import dataclass

import numpy as np

from kfa.plugins.reward._common import exp_kernel
from kfa.ranges import ranged
from kfa.registry import register
from kfa.xp import namespace


@dataclass
class Params:
    std: float = ranged(0.3, gt=0, unit="m")  # σ (m)


@register("reward", "motion_global_anchor_position", params=Params)
def motion_global_anchor_position(state, p: Params) -> np.ndarray:
    xp = namespace(state.joint_pos)
    a = state.anchor
    err = xp.sum((state.ref_body_pos_w[:, a] - state.body_pos_w[:, a]) ** 2, axis=-1)
    return exp_kernel(err, p.std)
