"""upright_bonus: 1 while the anchor body (torso) is above ``height`` m (world z)."""

from dataclasses import dataclass

import numpy as np

from kfa.errors import ParamError
from kfa.registry import register


@dataclass
class UprightParams:
    height: float = 0.6  # m

    def __post_init__(self) -> None:
        if self.height <= 0:
            raise ParamError("height", f"must be > 0 (m), got {self.height}")  # kfa adds the config key


@register("reward", "upright_bonus", params=UprightParams)
def upright_bonus(state, p: UprightParams) -> np.ndarray:
    """1 while the torso is above ``height`` (world z, m), else 0; use a positive weight."""
    return (state.body_pos_w[:, state.anchor, 2] > p.height).astype(float)
