"""1[shoulder_gap ≤ ε] · Σ_f sqrt(‖v_f,xy‖)·1[F_z,f > threshold]: feet_slip (world-frame foot speed
in m/s, vertical contact force in N) only once the robot has stood up (shoulders at most ε below the
reference). The authors' 969 policy: weight −1.0, ε 0.1 m. ε None = ``recovery.stand_epsilon``."""

from dataclasses import dataclass, field

import numpy as np

from kfa.plugins.reward._stand import after_stand
from kfa.plugins.reward.feet_slip import Params as FeetSlipParams
from kfa.plugins.reward.feet_slip import feet_slip
from kfa.ranges import ranged
from kfa.registry import register
from kfa.xp import namespace


@dataclass
class Params:
    threshold: float = ranged(8.0, ge=0, unit="N")  # N, vertical contact force that counts a foot as loaded
    stand_epsilon: float | None = ranged(None, ge=0, unit="m")  # ε (m); None: the state's (recovery.stand_epsilon)
    feet: list[str] = field(default_factory=list)  # empty: robot.feet_bodies


@register("reward", "feet_slip_after_stand", params=Params)
def feet_slip_after_stand(state, p: Params) -> np.ndarray:
    xp = namespace(state.joint_pos)
    slip = feet_slip(state, FeetSlipParams(threshold=p.threshold, feet=list(p.feet)))
    return xp.where(after_stand(state, p.stand_epsilon), slip, 0.0)
