"""Σ_j clip(q − upper′) + clip(lower′ − q) with soft limits = ``soft_ratio`` of the range about
its centre (rad). Use a negative weight."""

from dataclasses import dataclass, field

import numpy as np

from kfa.ranges import ranged
from kfa.registry import register
from kfa.xp import namespace


@dataclass
class Params:
    soft_ratio: float = ranged(0.9, gt=0, le=1)
    joints: list[str] = field(default_factory=lambda: [".*"])


@register("reward", "dof_position_limits", params=Params)
def dof_position_limits(state, p: Params) -> np.ndarray:
    xp = namespace(state.joint_pos)
    j = state.joint_index(p.joints)
    lo, hi = state.joint_limits[j, 0], state.joint_limits[j, 1]
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo) * p.soft_ratio
    q = state.joint_pos[:, j]
    return xp.sum(xp.clip(q - (mid + half), min=0.0) + xp.clip((mid - half) - q, min=0.0), axis=-1)
