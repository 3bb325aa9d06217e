"""No training: the action 0 at every step (PD targets at the default pose). The floor a trained
policy must beat: how long the bare robot holds, and what a lying, motionless robot earns."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from kfa.registry import register


@dataclass
class Params:
    pass


@register("algorithm", "zero_action", params=Params)
class ZeroAction:
    trains = False

    def __init__(self, params: Params, ctx: Any) -> None:
        self.ctx = ctx

    def train(self) -> dict[str, Any]:
        return {}

    def policy(self):
        def act(env) -> np.ndarray:
            return np.zeros((env.num_envs, env.num_actions))

        return act
