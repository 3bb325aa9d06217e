"""Σ_f ‖(p_f − p_root) − (p̂_f^rel − p̂_root^rel)‖² (m²): error of each root→foot vector (root =
pelvis, feet = robot.feet_bodies), robot vs the reference re-anchored to the robot (world frame, so
the reference's vectors are turned by the anchor's heading error only). Blind to where the robot is
in the plane; sees leg pose, root height over the feet and root tilt. Use a negative weight (the
authors' 0203 policy: −10)."""

from dataclasses import dataclass, field

import numpy as np

from kfa.registry import register
from kfa.xp import namespace


@dataclass
class Params:
    feet: list[str] = field(default_factory=list)  # empty: robot.feet_bodies


@register("reward", "root_feet_tracking_error", params=Params)
def root_feet_tracking_error(state, p: Params) -> np.ndarray:
    xp = namespace(state.joint_pos)
    f, r = state.body_index(p.feet or state.feet_bodies), state.root
    robot = xp.take(state.body_pos_w, f, axis=1) - state.body_pos_w[:, r:r + 1]
    ref = xp.take(state.ref_body_pos_rel, f, axis=1) - state.ref_body_pos_rel[:, r:r + 1]
    e = robot - ref
    return xp.sum(xp.sum(e * e, axis=-1), axis=-1)
