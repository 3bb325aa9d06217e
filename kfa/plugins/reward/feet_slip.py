"""Σ_f sqrt(‖v_f,xy‖)·1[F_z,f > threshold]: horizontal foot speed while the foot is loaded
(method.md §5; weight −2, ablation −3 / −5). Velocities world frame (m/s), forces N."""

from dataclasses import dataclass, field

import numpy as np

from kfa.registry import register


@dataclass
class Params:
    threshold: float = 8.0  # N, vertical contact force
    feet: list[str] = field(default_factory=list)  # empty: robot.feet_bodies


@register("reward", "feet_slip", params=Params)
def feet_slip(state, p: Params) -> np.ndarray:
    feet = p.feet or state.feet_bodies
    speed = np.linalg.norm(state.body_lin_vel_w[:, state.body_index(feet), :2], axis=-1)
    loaded = np.abs(state.contact_force_w[:, state.contact_index(feet), 2]) > p.threshold
    return np.sum(np.sqrt(speed) * loaded, axis=-1)
