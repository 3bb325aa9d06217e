"""upright_bonus: 1 while the anchor body (torso) is above ``height`` m (world z)."""

from dataclasses import dataclass

from kfa.errors import ParamError
from kfa.registry import register
from kfa.xp import namespace


@dataclass
class UprightParams:
    height: float = 0.6  # m

    def __post_init__(self) -> None:
        if self.height <= 0:
            raise ParamError("height", f"must be > 0 (m), got {self.height}")  # kfa adds the config key


@register("reward", "upright_bonus", params=UprightParams)
def upright_bonus(state, p: UprightParams):
    """1 while the torso is above ``height`` (world z, m), else 0; use a positive weight. Array-API
    code: the same function runs on numpy (CPU MuJoCo) and torch (MuJoCo Warp) states."""
    xp = namespace(state.joint_pos)
    z = state.body_pos_w[:, state.anchor, 2]
    return xp.astype(z > p.height, z.dtype)
