"""|ẑ_anchor − z_anchor| > threshold (m): BeyondMimic's z-only anchor check."""

from dataclasses import dataclass

import numpy as np

from kfa.ranges import ranged
from kfa.registry import register
from kfa.xp import namespace


@dataclass
class Params:
    threshold: float = ranged(0.25, gt=0, unit="m")


@register("termination", "anchor_height_error", params=Params)
def anchor_height_error(state, p: Params) -> np.ndarray:
    xp = namespace(state.joint_pos)
    a = state.anchor
    return xp.abs(state.ref_body_pos_w[:, a, 2] - state.body_pos_w[:, a, 2]) > p.threshold
