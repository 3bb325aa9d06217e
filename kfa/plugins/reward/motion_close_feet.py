"""max(0, min_distance − ‖(f_left − f_right)_xy‖) (m): how far the two feet are closer than
``min_distance`` in the horizontal plane (world frame). Horizontal, as holosoma's
``penalty_close_feet_xy`` (which uses the feet's xy only): a foot lifted above the other one
counts as close, since landing there would cross the legs. Use with weight −1000 (paper)."""

from dataclasses import dataclass, field

import numpy as np

from kfa.errors import ConfigError
from kfa.ranges import ranged
from kfa.registry import register
from kfa.xp import namespace


@dataclass
class Params:
    min_distance: float = ranged(0.16, ge=0, unit="m")  # m
    feet: list[str] = field(default_factory=list)  # [left, right]; empty: robot.feet_bodies


@register("reward", "motion_close_feet", params=Params)
def motion_close_feet(state, p: Params) -> np.ndarray:
    xp = namespace(state.joint_pos)
    feet = p.feet or state.feet_bodies
    if len(feet) != 2:
        raise ConfigError(f"feet: expected two feet bodies, got {list(feet)}")
    f = xp.take(state.body_pos_w, state.body_index(feet), axis=1)
    d = f[:, 0, :2] - f[:, 1, :2]
    return xp.clip(p.min_distance - xp.sqrt(xp.sum(d * d, axis=-1)), min=0.0)
