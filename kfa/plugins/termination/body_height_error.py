"""Any listed body's height differs from its re-anchored reference by > threshold (m)
(BeyondMimic's end-effector check: ankles and wrists)."""

from dataclasses import dataclass, field

import numpy as np

from kfa.registry import register


@dataclass
class Params:
    threshold: float = 0.25
    bodies: list[str] = field(default_factory=lambda: ["left_ankle_roll_link", "right_ankle_roll_link",
                                                       "left_wrist_yaw_link", "right_wrist_yaw_link"])


@register("termination", "body_height_error", params=Params)
def body_height_error(state, p: Params) -> np.ndarray:
    b = state.body_index(p.bodies)
    err = np.abs(state.ref_body_pos_rel[:, b, 2] - state.body_pos_w[:, b, 2])
    return np.any(err > p.threshold, axis=-1)
