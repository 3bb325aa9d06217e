"""exp(−mean_b ‖ω̂_b − ω_b‖² / σ²), world-frame angular velocities (BeyondMimic)."""

from dataclasses import dataclass, field

import numpy as np

from kfa.plugins.reward._common import bodies_or_all, exp_kernel, mean_squared_distance
from kfa.ranges import ranged
from kfa.registry import register


@dataclass
class Params:
    std: float = ranged(3.14, gt=0, unit="rad/s")  # σ (rad/s)
    bodies: list[str] = field(default_factory=list)


@register("reward", "motion_global_body_angular_velocity", params=Params)
def motion_global_body_angular_velocity(state, p: Params) -> np.ndarray:
    b = bodies_or_all(state, p.bodies)
    err = mean_squared_distance(state.ref_body_ang_vel_w[:, b], state.body_ang_vel_w[:, b])
    return exp_kernel(err, p.std)
