"""exp(−mean_b ‖p_b^rel − p_b‖² / σ²): reference bodies re-anchored to the robot (BeyondMimic)."""

from dataclasses import dataclass, field

import numpy as np

from kfa.plugins.reward._common import bodies_or_all, exp_kernel, mean_squared_distance
from kfa.ranges import ranged
from kfa.registry import register


@dataclass
class Params:
    std: float = ranged(0.3, gt=0, unit="m")  # σ (m)
    bodies: list[str] = field(default_factory=list)  # empty: all tracked bodies


@register("reward", "motion_relative_body_position", params=Params)
def motion_relative_body_position(state, p: Params) -> np.ndarray:
    b = bodies_or_all(state, p.bodies)
    err = mean_squared_distance(state.ref_body_pos_rel[:, b], state.body_pos_w[:, b])
    return exp_kernel(err, p.std)
