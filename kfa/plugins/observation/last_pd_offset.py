"""The previous action as the PD-target offset from the default pose, action_scale · a (J, rad):
holosoma's ``actions`` term (its PD target is default pose + 1.0 · action)."""

from dataclasses import dataclass
from typing import Any

import numpy as np

from kfa.errors import ParamError
from kfa.ranges import ranged
from kfa.registry import register
from kfa.robot import match_joints
from kfa.xp import asarray_like


@dataclass
class Params:
    action_scale: Any = ranged(1.0, gt=0)  # env.action_scale: a number or {joint regex: scale} (conf: ${env.action_scale})

    def __post_init__(self) -> None:
        if isinstance(self.action_scale, bool) or not isinstance(self.action_scale, (int, float, dict)):
            raise ParamError("action_scale",
                             f"expected a number or a mapping joint regex → scale, got {self.action_scale!r}")


def _scale(state, scale: Any) -> np.ndarray:
    """(J,) numpy scale per joint, robot joint order."""
    if not isinstance(scale, dict):
        return np.full(len(state.joint_names), float(scale))
    out = np.full(len(state.joint_names), np.nan)
    for pat, v in scale.items():
        out[match_joints(state.joint_names, [pat], "joints")] = float(v)
    if np.isnan(out).any():
        missing = [n for n, v in zip(state.joint_names, out) if np.isnan(v)]
        raise ParamError("action_scale", f"no scale for joints {missing}")
    return out


@register("observation", "last_pd_offset", params=Params)
def last_pd_offset(state, p: Params) -> np.ndarray:
    scale = state.cached(("last_pd_offset", repr(p.action_scale)),
                         lambda: asarray_like(_scale(state, p.action_scale), state.action))
    return state.action * scale
