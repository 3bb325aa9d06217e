"""exp(−angle(q̂_anchor, q_anchor)² / σ²), world frame (BeyondMimic)."""

from dataclasses import dataclass

import numpy as np

from kfa.geometry import quat_angle
from kfa.plugins.reward._common import exp_kernel
from kfa.ranges import ranged
from kfa.registry import register


@dataclass
class Params:
    std: float = ranged(0.4, gt=0, unit="rad")  # σ (rad)


@register("reward", "motion_global_anchor_orientation", params=Params)
def motion_global_anchor_orientation(state, p: Params) -> np.ndarray:
    a = state.anchor
    err = quat_angle(state.ref_body_quat_w[:, a], state.body_quat_w[:, a]) ** 2
    return exp_kernel(err, p.std)
