"""Centre-of-mass offset of one body per model variant: body_ipos += U[−offset, offset] per axis
(m, body frame). The body's mass and inertia stay; the whole-robot CoM sensor follows."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kfa.env.events import event_spec
from kfa.plugins.event._ranges import numbers
from kfa.ranges import ranged
from kfa.registry import register


@dataclass
class Params:
    body: str = "torso_link"
    offset: list[float] = ranged(factory=lambda: [0.025, 0.05, 0.05], ge=0, unit="m")  # m, half-widths x y z

    def __post_init__(self) -> None:
        self.offset = numbers("offset", self.offset, 3, "m, half-widths x y z")


@register("event", "torso_com", params=Params)
@event_spec("startup", model=True)
def torso_com(events, ids: np.ndarray, rng: np.random.Generator, p: Params) -> None:
    """Shift ``body``'s centre of mass by U[−offset, offset] (m, body frame) per model variant."""
    b = events.body_id(p.body)
    half = np.asarray(p.offset)
    delta = rng.uniform(-1.0, 1.0, size=(len(ids), 3)) * half
    events.pool.field("body_ipos")[ids, b] = events.pool.base.body_ipos[b] + delta
    events.pool.record("torso_com", ids, delta)
