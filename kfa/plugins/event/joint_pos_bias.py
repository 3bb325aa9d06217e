"""Joint position bias per environment: the zero of each joint's PD target is off by
b ~ U[−bias, bias] (rad), i.e. the actuators servo to target + b (a calibration offset the policy
does not observe). Drawn at each reset by default (``mode: startup``: once per environment)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from kfa.env.events import event_spec
from kfa.errors import ParamError
from kfa.ranges import ranged
from kfa.registry import register


@dataclass
class Params:
    bias: float = ranged(0.025, ge=0, unit="rad")  # rad, half-width
    joints: list[str] = field(default_factory=lambda: [".*"])

    def __post_init__(self) -> None:
        if not self.bias >= 0:
            raise ParamError("bias", f"must be >= 0 (rad), got {self.bias}")


@register("event", "joint_pos_bias", params=Params)
@event_spec("reset", "startup")
def joint_pos_bias(events, ids: np.ndarray, rng: np.random.Generator, p: Params) -> None:
    """PD-target offsets U[−bias, bias] (rad) of ``joints`` for the environments ``ids``."""
    j = events.joint_index(p.joints)
    events.target_offset[ids[:, None], j[None, :]] = rng.uniform(-p.bias, p.bias, size=(len(ids), len(j)))
