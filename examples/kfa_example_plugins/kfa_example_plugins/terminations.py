"""torso_below: the episode ends while the anchor body (torso) is below ``height`` m (world z)."""

from dataclasses import dataclass

from kfa.ranges import ranged
from kfa.registry import register


@dataclass
class TorsoBelowParams:
    height: float = ranged(0.3, gt=0, unit="m")


@register("termination", "torso_below", params=TorsoBelowParams)
def torso_below(state, p: TorsoBelowParams):
    """True while the torso is below ``height`` (world z, m); combine with ``patience_s``."""
    return state.body_pos_w[:, state.anchor, 2] < p.height
