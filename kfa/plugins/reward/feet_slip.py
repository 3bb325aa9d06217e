"""Σ_f sqrt(‖v_f,xy‖)·1[F_z,f > threshold]: horizontal foot speed while the foot is loaded
(method.md §5; weight −2, ablation −3 / −5). Velocities world frame (m/s), forces N."""

from dataclasses import dataclass, field

import numpy as np

from kfa.ranges import ranged
from kfa.registry import register
from kfa.xp import namespace


@dataclass
class Params:
    threshold: float = ranged(8.0, ge=0, unit="N")  # N, vertical contact force
    feet: list[str] = field(default_factory=list)  # empty: robot.feet_bodies


@register("reward", "feet_slip", params=Params)
def feet_slip(state, p: Params) -> np.ndarray:
    xp = namespace(state.joint_pos)
    feet = p.feet or state.feet_bodies
    speed = xp.linalg.vector_norm(state.body_lin_vel_w[:, state.body_index(feet), :2], axis=-1)
    loaded = xp.abs(state.contact_force_w[:, state.contact_index(feet), 2]) > p.threshold
    return xp.sum(xp.where(loaded, xp.sqrt(speed), 0.0), axis=-1)
