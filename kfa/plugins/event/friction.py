"""Floor friction per model variant: µ_s ~ U[static_range], µ_d ~ U[dynamic_range] (clipped to µ_s),
MuJoCo's one sliding coefficient from them (``coefficient``).

MuJoCo has a single sliding coefficient µ: its friction cone bounds the tangential contact force
by µ·f_n both while a contact sticks and while it slides, so µ is the static and the dynamic
coefficient at once. The term draws (µ_s, µ_d) as IsaacLab's ``randomize_rigid_body_material``
does (µ_d ≤ µ_s) and gives MuJoCo ``coefficient``: ``static`` (default: µ = µ_s, what decides
whether a stance foot slips), ``dynamic`` (µ = µ_d) or ``mean`` ((µ_s + µ_d) / 2). It sets the
sliding friction of every robot–floor contact: the floor geom's (the floor gets geom priority 1, so
its parameters win over the robot geom's) and the feet's explicit floor ``<pair>``s (both tangential
directions); torsional and rolling friction and robot self-contacts are untouched.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kfa.env.events import event_spec
from kfa.errors import ParamError
from kfa.plugins.event._ranges import interval
from kfa.ranges import ranged
from kfa.registry import register

COEFFICIENTS = ("static", "dynamic", "mean")


@dataclass
class Params:
    static_range: list[float] = ranged(factory=lambda: [0.3, 1.6], ge=0)
    dynamic_range: list[float] = ranged(factory=lambda: [0.3, 1.2], ge=0)
    coefficient: str = "static"  # static | dynamic | mean: which MuJoCo's single µ is

    def __post_init__(self) -> None:
        self.static_range = interval("static_range", self.static_range, "friction coefficient")
        self.dynamic_range = interval("dynamic_range", self.dynamic_range, "friction coefficient")
        if self.coefficient not in COEFFICIENTS:
            raise ParamError("coefficient", f"expected one of {list(COEFFICIENTS)}, got {self.coefficient!r}")


def sample(rng: np.random.Generator, n: int, p: Params) -> np.ndarray:
    mu_s = rng.uniform(*p.static_range, size=n)
    mu_d = np.minimum(rng.uniform(*p.dynamic_range, size=n), mu_s)
    return {"static": mu_s, "dynamic": mu_d, "mean": 0.5 * (mu_s + mu_d)}[p.coefficient]


@register("event", "friction", params=Params)
@event_spec("startup", model=True)
def friction(events, ids: np.ndarray, rng: np.random.Generator, p: Params) -> None:
    """Sliding friction of the robot–floor contacts per model variant (see the module doc)."""
    pool, floor, pairs = events.pool, events.floor_geom, events.floor_pairs
    mu = sample(rng, len(ids), p)
    pool.field("geom_friction")[ids, floor, 0] = mu
    pool.field("geom_priority")[ids, floor] = 1
    if len(pairs):
        pool.field("pair_friction")[ids[:, None], pairs[None, :], :2] = mu[:, None, None]
    pool.record("friction", ids, mu)
