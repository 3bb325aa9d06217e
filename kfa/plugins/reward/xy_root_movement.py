"""‖p_xy − p_xy^prev‖: horizontal distance (m, world frame) the root (pelvis) moved over the last
control step. Use a negative weight; with ``gate: below_reference`` it is the paper's
penalty_xy_root_movement_before_stand (r_rc, −1), with ``gate: stood`` and ``stand_epsilon: 0.01``
the authors' after-stand drift penalty. ``body`` tracks another body instead of the root (the
authors' code drifts the anchor, torso_link)."""

from dataclasses import dataclass

import numpy as np

from kfa.registry import register
from kfa.xp import namespace


@dataclass
class Params:
    body: str | None = None  # None: the root body (pelvis)


@register("reward", "xy_root_movement", params=Params)
def xy_root_movement(state, p: Params) -> np.ndarray:
    xp = namespace(state.joint_pos)
    b = state.root if p.body is None else int(state.body_index([p.body])[0])
    d = state.body_pos_w[:, b, :2] - state.prev_body_pos_w[:, b, :2]
    return xp.sqrt(xp.sum(d * d, axis=-1))
