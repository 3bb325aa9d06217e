"""Σ_j (a_j − a_j,prev)² over the selected joints (policy-action units). Use a negative weight;
``joints`` (regular expressions) gives the knee/ankle variants of method.md §5."""

from dataclasses import dataclass, field

import numpy as np

from kfa.registry import register
from kfa.xp import namespace


@dataclass
class Params:
    joints: list[str] = field(default_factory=lambda: [".*"])


@register("reward", "action_rate", params=Params)
def action_rate(state, p: Params) -> np.ndarray:
    xp = namespace(state.joint_pos)
    j = state.joint_index(p.joints)
    return xp.sum((state.action[:, j] - state.prev_action[:, j]) ** 2, axis=-1)
