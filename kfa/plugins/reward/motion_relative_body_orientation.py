"""exp(−mean_b angle(q_b^rel, q_b)² / σ²): re-anchored reference orientations (BeyondMimic)."""

from dataclasses import dataclass, field

import numpy as np

from kfa.geometry import quat_angle
from kfa.plugins.reward._common import bodies_or_all, exp_kernel
from kfa.ranges import ranged
from kfa.registry import register
from kfa.xp import namespace


@dataclass
class Params:
    std: float = ranged(0.4, gt=0, unit="rad")  # σ (rad)
    bodies: list[str] = field(default_factory=list)


@register("reward", "motion_relative_body_orientation", params=Params)
def motion_relative_body_orientation(state, p: Params) -> np.ndarray:
    xp = namespace(state.joint_pos)
    b = bodies_or_all(state, p.bodies)
    err = xp.mean(quat_angle(state.ref_body_quat_rel[:, b], state.body_quat_w[:, b]) ** 2, axis=-1)
    return exp_kernel(err, p.std)
