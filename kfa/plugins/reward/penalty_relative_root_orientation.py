"""angle(q_root^rel, q_root)² (rad²): squared geodesic angle between the re-anchored reference root
(pelvis) orientation and the robot's (world frame, wxyz). The re-anchoring only turns the reference
by the anchor's heading error, so this sees the root's roll/pitch and its yaw relative to the
anchor. Use a negative weight (paper −1.0; authors −0.25 in 969, −0.5 in 0203)."""

from dataclasses import dataclass

import numpy as np

from kfa.geometry import quat_angle
from kfa.registry import register


@dataclass
class Params:
    pass


@register("reward", "penalty_relative_root_orientation", params=Params)
def penalty_relative_root_orientation(state, p: Params) -> np.ndarray:
    r = state.root
    angle = quat_angle(state.ref_body_quat_rel[:, r], state.body_quat_w[:, r])
    return angle * angle
