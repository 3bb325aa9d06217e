"""Σ_shoulders ((p_b^rel)_z − (p_b)_z)² (m², method.md §5, r_rc): squared height error of each
shoulder body, re-anchored reference vs robot (z is world height; the re-anchoring keeps the
reference's heights). Use a negative weight (paper and authors −2.0), with ``gate: recovering`` for
the paper's 1_rc. ``bodies`` empty = ``robot.shoulder_bodies``."""

from dataclasses import dataclass, field

import numpy as np

from kfa.registry import register
from kfa.xp import namespace


@dataclass
class Params:
    bodies: list[str] = field(default_factory=list)  # empty: robot.shoulder_bodies


@register("reward", "penalty_relative_shoulder_height", params=Params)
def penalty_relative_shoulder_height(state, p: Params) -> np.ndarray:
    xp = namespace(state.joint_pos)
    b = state.body_index(p.bodies or state.shoulder_bodies)
    dz = xp.take(state.ref_body_pos_rel[:, :, 2], b, axis=1) - xp.take(state.body_pos_w[:, :, 2], b, axis=1)
    return xp.sum(dz * dz, axis=-1)
