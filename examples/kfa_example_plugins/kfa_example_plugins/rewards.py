"""upright_bonus: 1 while the anchor body (torso) is above ``height`` m (world z)."""

from dataclasses import dataclass

from kfa.ranges import ranged
from kfa.registry import register
from kfa.xp import namespace


@dataclass
class UprightParams:
    height: float = ranged(0.6, gt=0, unit="m")  # kfa refuses values outside the range, naming the key


@register("reward", "upright_bonus", params=UprightParams)
def upright_bonus(state, p: UprightParams):
    """1 while the torso is above ``height`` (world z, m), else 0; use a positive weight. Array-API
    code: the same function runs on numpy (CPU MuJoCo) and torch (MuJoCo Warp) states."""
    xp = namespace(state.joint_pos)
    z = state.body_pos_w[:, state.anchor, 2]
    return xp.astype(z > p.height, z.dtype)
