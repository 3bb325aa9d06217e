"""Σ_j (a_j − 2·a_j,prev + a_j,prev_prev)² over the selected joints: the second difference of the
policy actions over three control steps (policy-action units; the three are zero at an episode
start). Use a negative weight (the authors' 969 policy: −0.5)."""

from dataclasses import dataclass, field

import numpy as np

from kfa.registry import register
from kfa.xp import namespace


@dataclass
class Params:
    joints: list[str] = field(default_factory=lambda: [".*"])  # regular expressions


@register("reward", "action_acceleration", params=Params)
def action_acceleration(state, p: Params) -> np.ndarray:
    xp = namespace(state.joint_pos)
    j = state.joint_index(p.joints)
    acc = (xp.take(state.action, j, axis=1) - 2.0 * xp.take(state.prev_action, j, axis=1)
           + xp.take(state.prev_prev_action, j, axis=1))
    return xp.sum(acc * acc, axis=-1)
