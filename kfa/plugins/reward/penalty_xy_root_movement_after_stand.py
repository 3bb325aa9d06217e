"""1[shoulder_gap ≤ ε] · ‖c_xy − c_xy^prev‖: horizontal distance (m, world frame) the root (pelvis)
moved over the last control step, only once the robot has stood up, i.e. its shoulders are at most
ε below the reference's (shoulders above the reference count as stood). The authors' 969 policy
uses ε = 0.01 m: the drift is penalised only while the shoulder height is tracked to within 1 cm, so
the robot that has got up keeps its place. Use a negative weight (authors −1.0). ε None =
``recovery.stand_epsilon``; ``body`` as in penalty_xy_root_movement_before_stand."""

from dataclasses import dataclass

import numpy as np

from kfa.plugins.reward._stand import after_stand, xy_step
from kfa.ranges import ranged
from kfa.registry import register
from kfa.xp import namespace


@dataclass
class Params:
    stand_epsilon: float | None = ranged(None, ge=0, unit="m")  # ε (m); None: the state's (recovery.stand_epsilon)
    body: str | None = None  # None: the root body (pelvis)


@register("reward", "penalty_xy_root_movement_after_stand", params=Params)
def penalty_xy_root_movement_after_stand(state, p: Params) -> np.ndarray:
    xp = namespace(state.joint_pos)
    return xp.where(after_stand(state, p.stand_epsilon), xy_step(state, p.body), 0.0)
