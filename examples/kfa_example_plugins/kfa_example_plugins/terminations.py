"""torso_below: the episode ends while the anchor body (torso) is below ``height`` m (world z)."""

from dataclasses import dataclass

from kfa.registry import register


@dataclass
class TorsoBelowParams:
    height: float = 0.3  # m


@register("termination", "torso_below", params=TorsoBelowParams)
def torso_below(state, p: TorsoBelowParams):
    """True while the torso is below ``height`` (world z, m); combine with ``patience_s``."""
    return state.body_pos_w[:, state.anchor, 2] < p.height
