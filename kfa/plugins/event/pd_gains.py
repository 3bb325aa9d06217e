"""PD gains per model variant: kp × U[kp_range], kd × U[kd_range], per joint (or one factor for all
of ``joints`` with ``per_joint: false``). The position actuators' gain and bias parameters are
scaled together (τ = kp·(target − q) − kd·q̇, effort limits unchanged)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from kfa.env.events import event_spec
from kfa.plugins.event._ranges import interval
from kfa.ranges import ranged
from kfa.registry import register


@dataclass
class Params:
    kp_range: list[float] = ranged(factory=lambda: [0.9, 1.1], ge=0)  # scale factors
    kd_range: list[float] = ranged(factory=lambda: [0.9, 1.1], ge=0)
    joints: list[str] = field(default_factory=lambda: [".*"])
    per_joint: bool = True  # false: one kp and one kd factor per variant for all of `joints`

    def __post_init__(self) -> None:
        self.kp_range = interval("kp_range", self.kp_range, "scale factor")
        self.kd_range = interval("kd_range", self.kd_range, "scale factor")


@register("event", "pd_gains", params=Params)
@event_spec("startup", model=True)
def pd_gains(events, ids: np.ndarray, rng: np.random.Generator, p: Params) -> None:
    """Scale kp and kd of the actuators of ``joints`` per model variant."""
    act = events.actuators(p.joints)
    width = len(act) if p.per_joint else 1
    s_kp = rng.uniform(*p.kp_range, size=(len(ids), width))
    s_kd = rng.uniform(*p.kd_range, size=(len(ids), width))
    base = events.pool.base
    kp0, kd0 = base.actuator_gainprm[act, 0], -base.actuator_biasprm[act, 2]
    gain, bias = events.pool.field("actuator_gainprm"), events.pool.field("actuator_biasprm")
    rows, cols = ids[:, None], act[None, :]
    gain[rows, cols, 0] = kp0 * s_kp
    bias[rows, cols, 1] = -kp0 * s_kp
    bias[rows, cols, 2] = -kd0 * s_kd
    events.pool.record("kp_scale", ids, np.broadcast_to(s_kp, (len(ids), len(act))))
    events.pool.record("kd_scale", ids, np.broadcast_to(s_kd, (len(ids), len(act))))
