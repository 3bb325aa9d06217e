"""No training: send the reference joint angles as PD targets (a = (q̂ − q_default) / scale).
Tells how hard a motion is for the bare robot."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from kfa.plugins.algorithm._fixed_policy import FixedPolicy
from kfa.registry import register


@dataclass
class Params:
    pass


@register("algorithm", "reference_replay", params=Params)
class ReferenceReplay(FixedPolicy):
    """No training: send the reference joint angles as PD targets (a = (q̂ − q_default) / scale)."""

    def action(self, env: Any) -> np.ndarray:
        return (env.state.ref_joint_pos - env.robot.default_joint_pos) / env.action_scale
