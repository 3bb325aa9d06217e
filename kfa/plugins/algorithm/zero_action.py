"""No training: the action 0 at every step (PD targets at the default pose). The floor a trained
policy must beat: how long the bare robot holds, and what a lying, motionless robot earns."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from kfa.plugins.algorithm._fixed_policy import FixedPolicy
from kfa.registry import register


@dataclass
class Params:
    pass


@register("algorithm", "zero_action", params=Params)
class ZeroAction(FixedPolicy):
    """No training: the action 0 at every step (PD targets at the default pose)."""

    def action(self, env: Any) -> np.ndarray:
        return np.zeros((env.num_envs, env.num_actions))
