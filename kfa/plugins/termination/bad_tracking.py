"""KungFuAthlete's bad-tracking test (method.md §6): anchor position error > pos_threshold (m,
world), or gravity-direction difference > ori_threshold, or any listed body farther than
body_threshold (m) from its re-anchored reference. Combine with ``patience_s`` for recovery."""

from dataclasses import dataclass, field

import numpy as np

from kfa.plugins.termination.anchor_gravity_error import gravity_z_difference
from kfa.ranges import ranged
from kfa.registry import register
from kfa.xp import namespace


@dataclass
class Params:
    pos_threshold: float = ranged(0.5, gt=0, unit="m")
    ori_threshold: float = ranged(0.8, gt=0, unit="rad")
    body_threshold: float = ranged(0.25, gt=0, unit="m")
    bodies: list[str] = field(default_factory=list)  # empty: robot.feet_bodies + robot.hand_bodies


@register("termination", "bad_tracking", params=Params)
def bad_tracking(state, p: Params) -> np.ndarray:
    xp = namespace(state.joint_pos)
    a = state.anchor
    pos_bad = xp.linalg.vector_norm(state.ref_body_pos_w[:, a] - state.body_pos_w[:, a], axis=-1) > p.pos_threshold
    ori_bad = gravity_z_difference(state) > p.ori_threshold
    b = state.body_index(p.bodies or state.feet_bodies + state.hand_bodies)
    body_bad = xp.any(xp.linalg.vector_norm(state.ref_body_pos_rel[:, b] - state.body_pos_w[:, b], axis=-1) > p.body_threshold, axis=-1)
    return pos_bad | ori_bad | body_bad
