"""1[shoulder_gap > ε] · Σ_j (a_j − a_j,prev)² (method.md §5, r_rc): the action rate (policy-action
units) while the shoulders are more than ε below the reference. Use a negative weight (paper −2.0),
with ``gate: recovering`` for the paper's 1_rc. ε None = ``recovery.stand_epsilon`` (authors 0.1 m)."""

from dataclasses import dataclass, field

import numpy as np

from kfa.plugins.reward._stand import before_stand
from kfa.plugins.reward.action_rate import Params as ActionRateParams
from kfa.plugins.reward.action_rate import action_rate
from kfa.ranges import ranged
from kfa.registry import register
from kfa.xp import namespace


@dataclass
class Params:
    stand_epsilon: float | None = ranged(None, ge=0, unit="m")  # ε (m); None: the state's (recovery.stand_epsilon)
    joints: list[str] = field(default_factory=lambda: [".*"])  # regular expressions


@register("reward", "penalty_action_rate_before_stand", params=Params)
def penalty_action_rate_before_stand(state, p: Params) -> np.ndarray:
    xp = namespace(state.joint_pos)
    rate = action_rate(state, ActionRateParams(joints=list(p.joints)))
    return xp.where(before_stand(state, p.stand_epsilon), rate, 0.0)
