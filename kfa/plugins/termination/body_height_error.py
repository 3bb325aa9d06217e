"""Any listed body's height differs from its re-anchored reference by > threshold (m)
(BeyondMimic's end-effector check; default bodies: the robot's feet and hands)."""

from dataclasses import dataclass, field

import numpy as np

from kfa.ranges import ranged
from kfa.registry import register
from kfa.xp import namespace


@dataclass
class Params:
    threshold: float = ranged(0.25, gt=0, unit="m")
    bodies: list[str] = field(default_factory=list)  # empty: robot.feet_bodies + robot.hand_bodies


@register("termination", "body_height_error", params=Params)
def body_height_error(state, p: Params) -> np.ndarray:
    xp = namespace(state.joint_pos)
    b = state.body_index(p.bodies or state.feet_bodies + state.hand_bodies)
    err = xp.abs(state.ref_body_pos_rel[:, b, 2] - state.body_pos_w[:, b, 2])
    return xp.any(err > p.threshold, axis=-1)
