"""Action delay per environment: d ~ U{steps[0] .. steps[1]} control steps, drawn at each reset;
the actuators then receive the PD targets of d steps ago (d = 1 replays the previous action; at an
episode's start the earlier targets are the default pose, action 0)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kfa.env.events import event_spec
from kfa.errors import ParamError
from kfa.ranges import ranged
from kfa.registry import register


@dataclass
class Params:
    steps: list[int] = ranged(factory=lambda: [0, 1], ge=0)  # [min, max] control steps, inclusive

    def __post_init__(self) -> None:
        s = self.steps
        if len(s) != 2 or not 0 <= s[0] <= s[1]:
            raise ParamError("steps", f"expected [min, max] control steps with 0 <= min <= max, got {list(s)}")


@register("event", "action_delay", params=Params)
@event_spec("reset", "startup")
def action_delay(events, ids: np.ndarray, rng: np.random.Generator, p: Params) -> None:
    """Delay (control steps) of the PD targets of the environments ``ids``."""
    lo, hi = int(p.steps[0]), int(p.steps[1])
    events.require_action_history(hi)
    events.action_delay[ids] = rng.integers(lo, hi + 1, size=len(ids))
