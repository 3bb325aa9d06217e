"""Root-velocity pushes: add U[−lin_vel, lin_vel] (m/s) and U[−ang_vel, ang_vel] (rad/s), per axis
x y z of the world frame, to the root (pelvis free joint) velocity of the environments that are due.
Default mode ``interval`` (every U[interval_range_s] s per environment, e.g. [1, 3])."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kfa.env.events import event_spec
from kfa.plugins.event._ranges import numbers
from kfa.ranges import ranged
from kfa.registry import register


@dataclass
class Params:
    lin_vel: list[float] = ranged(factory=lambda: [0.5, 0.5, 0.2], ge=0, unit="m/s")  # m/s, half-widths x y z (world)
    ang_vel: list[float] = ranged(factory=lambda: [0.52, 0.52, 0.78], ge=0, unit="rad/s")  # rad/s, half-widths x y z (world)

    def __post_init__(self) -> None:
        self.lin_vel = numbers("lin_vel", self.lin_vel, 3, "m/s, half-widths x y z")
        self.ang_vel = numbers("ang_vel", self.ang_vel, 3, "rad/s, half-widths x y z")


@register("event", "push", params=Params)
@event_spec("interval", "reset")
def push(events, ids: np.ndarray, rng: np.random.Generator, p: Params) -> None:
    """Add a uniformly drawn world-frame velocity to the root of ``ids``."""
    half = np.concatenate([p.lin_vel, p.ang_vel])
    events.push_root(ids, rng.uniform(-1.0, 1.0, size=(len(ids), 6)) * half)
