"""Σ_b 1[‖F_b‖ > threshold] over bodies with collision geometry except ``exclude`` (default: the
robot's feet and hands), from MuJoCo's net contact force per body (N). Use a negative weight."""

from dataclasses import dataclass

import numpy as np

from kfa.ranges import ranged
from kfa.registry import register
from kfa.xp import namespace


@dataclass
class Params:
    threshold: float = ranged(1.0, ge=0, unit="N")  # N
    exclude: list[str] | None = None  # None: robot.feet_bodies + robot.hand_bodies


@register("reward", "undesired_contacts", params=Params)
def undesired_contacts(state, p: Params) -> np.ndarray:
    xp = namespace(state.joint_pos)
    exclude = (state.feet_bodies + state.hand_bodies) if p.exclude is None else tuple(p.exclude)
    state.contact_index(exclude)  # every excluded name must be a body with collision geometry
    keep = [n for n in state.contact_body_names if n not in set(exclude)]
    f = xp.linalg.vector_norm(state.contact_force_w[:, state.contact_index(keep)], axis=-1)
    return xp.sum(xp.astype(f > p.threshold, f.dtype), axis=-1)
