"""1[shoulder_gap > ε] · ‖c_xy − c_xy^prev‖ (method.md §5, r_rc): horizontal distance (m, world
frame) the root (pelvis) moved over the last control step, while the shoulders are more than ε below
the reference (the robot has not stood up). Use a negative weight (paper −1.0), with
``gate: recovering`` for the paper's 1_rc. ε None = ``recovery.stand_epsilon`` (authors 0.1 m).
``body`` tracks another body instead of the root (the authors' code drifts the anchor, torso_link)."""

from dataclasses import dataclass

import numpy as np

from kfa.plugins.reward._stand import before_stand, xy_step
from kfa.ranges import ranged
from kfa.registry import register
from kfa.xp import namespace


@dataclass
class Params:
    stand_epsilon: float | None = ranged(None, ge=0, unit="m")  # ε (m); None: the state's (recovery.stand_epsilon)
    body: str | None = None  # None: the root body (pelvis)


@register("reward", "penalty_xy_root_movement_before_stand", params=Params)
def penalty_xy_root_movement_before_stand(state, p: Params) -> np.ndarray:
    xp = namespace(state.joint_pos)
    return xp.where(before_stand(state, p.stand_epsilon), xy_step(state, p.body), 0.0)
