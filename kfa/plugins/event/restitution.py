"""Floor restitution per model variant, e ~ U[range], realised as the contact damping at the nominal
contact stiffness.

MuJoCo has no restitution coefficient: a contact is a soft constraint whose reference dynamics
are a spring–damper set by ``solref``. The term keeps each robot–floor contact's stiffness k and
sets its damping b so that the contact rebounds with e: solref becomes MuJoCo's direct form
(−k, −b), b = 2ζ√k (the nominal (timeconst, dampratio) = (τ, 1) is k = 1/τ², b = 2/τ, i.e. ζ = 1).
ζ(e) comes from a calibration in MuJoCo itself (:func:`calibration`): a ball dropped at 1 m/s
onto a floor with the contact's stiffness, solimp, the model's timestep and integrator rebounds
with e(ζ), measured on ζ ∈ [0.05, 1] and interpolated. Two contact classes: the floor geom (every
robot geom but the feet; the floor gets geom priority 1, so its solref is the contact's) and the
feet's explicit floor ``<pair>``s. At the 5 ms timestep the nominal contacts (ζ = 1) already
rebound e₀ ≈ 0.15 (floor, τ = 0.02 s) and ≈ 0.23 (feet pairs, τ = 0.01 s); more damping at the
same stiffness is unstable at this timestep and a softer spring would let the feet sink, so a
sampled e < e₀ gives the nominal contact: the realised restitution is max(e, e₀). Recorded per
variant: ``restitution`` (sampled e), ``restitution_floor`` and ``restitution_feet`` (realised).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import mujoco
import numpy as np

from kfa.env.events import event_spec
from kfa.plugins.event._ranges import interval
from kfa.ranges import ranged
from kfa.registry import register

IMPACT_SPEED = 1.0  # m/s, the calibration drop
GRID = np.geomspace(0.05, 1.0, 24)  # damping ratios ζ of the calibration (1: the nominal, critical)

_DROP = """<mujoco><worldbody>
<geom name="floor" type="plane" size="0 0 0.05"/>
<body pos="0 0 0.2"><freejoint/><geom name="ball" type="sphere" size="0.05" mass="1"/></body>
</worldbody></mujoco>"""


@dataclass
class Params:
    range: list[float] = ranged(factory=lambda: [0.0, 0.5], ge=0, le=1)  # restitution coefficient e

    def __post_init__(self) -> None:
        self.range = interval("range", self.range, "restitution coefficient", 0.0, 0.9)


def stiffness_damping(solref: np.ndarray) -> tuple[float, float]:
    """(k, b) of a solref in either MuJoCo form: (timeconst, dampratio) or (−k, −b)."""
    a, c = float(solref[0]), float(solref[1])
    if a > 0:
        return 1.0 / (a * a * c * c), 2.0 / a
    return -a, -c


def rebound(timestep: float, k: float, b: float, solimp: tuple, integrator: int, cone: int,
            speed: float = IMPACT_SPEED) -> float:
    """Measured restitution of a ball dropped at ``speed`` onto a floor whose contact has
    stiffness ``k`` and damping ``b`` (MuJoCo's direct solref form) and ``solimp``."""
    m = _drop_model(timestep, tuple(solimp), integrator, cone)
    m.geom_solref[:] = (-k, -b)
    d = mujoco.MjData(m)
    d.qpos[2] = 0.05 + 5e-4
    d.qvel[2] = -speed
    up = 0.0
    for _ in range(int(round(0.5 / timestep))):
        mujoco.mj_step(m, d)
        up = max(up, float(d.qvel[2]))
    return up / speed


@functools.lru_cache(maxsize=8)
def _drop_model(timestep: float, solimp: tuple, integrator: int, cone: int) -> mujoco.MjModel:
    m = mujoco.MjModel.from_xml_string(_DROP)
    m.opt.timestep, m.opt.integrator, m.opt.cone = timestep, integrator, cone
    m.geom_solimp[:] = solimp
    return m


@functools.lru_cache(maxsize=32)
def calibration(timestep: float, k: float, solimp: tuple, integrator: int, cone: int) -> tuple[np.ndarray, np.ndarray]:
    """(ζ grid, measured e) of a contact with stiffness ``k``; e is made non-increasing in ζ."""
    e = np.array([rebound(timestep, k, 2.0 * z * np.sqrt(k), solimp, integrator, cone) for z in GRID])
    return GRID, np.minimum.accumulate(e)


def damping_ratio(e: np.ndarray, zetas: np.ndarray, rebounds: np.ndarray) -> np.ndarray:
    """ζ(e) on a calibration curve; e below the curve's lowest (ζ = 1) value gives ζ = 1."""
    return np.interp(np.asarray(e, dtype=float), rebounds[::-1], zetas[::-1])


def realise(model: mujoco.MjModel, solref: np.ndarray, solimp: np.ndarray, e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(n, 2) direct-form solrefs giving restitution ``e`` (n,) at ``solref``'s stiffness, and the
    realised restitution max(e, e₀) (interpolated on the calibration)."""
    k, _ = stiffness_damping(solref)
    zetas, rebounds = calibration(float(model.opt.timestep), k, tuple(float(v) for v in solimp),
                                  int(model.opt.integrator), int(model.opt.cone))
    zeta = damping_ratio(e, zetas, rebounds)
    out = np.stack([np.full(len(zeta), -k), -2.0 * zeta * np.sqrt(k)], axis=-1)
    return out, np.interp(zeta, zetas, rebounds)


@register("event", "restitution", params=Params)
@event_spec("startup", model=True)
def restitution(events, ids: np.ndarray, rng: np.random.Generator, p: Params) -> None:
    """Robot–floor contact damping for a sampled restitution per model variant (see the module doc)."""
    pool, floor, pairs = events.pool, events.floor_geom, events.floor_pairs
    base = pool.base
    e = rng.uniform(*p.range, size=len(ids))
    solref, realised = realise(base, base.geom_solref[floor], base.geom_solimp[floor], e)
    pool.field("geom_solref")[ids, floor] = solref
    pool.field("geom_priority")[ids, floor] = 1
    pool.record("restitution", ids, e)
    pool.record("restitution_floor", ids, realised)
    if len(pairs):
        pair_solref = pool.field("pair_solref")
        keys = {(tuple(base.pair_solref[q]), tuple(base.pair_solimp[q])) for q in pairs}
        for ref, imp in sorted(keys):  # contact classes among the pairs (one for the G1's feet)
            sel = pairs[[tuple(base.pair_solref[q]) == ref and tuple(base.pair_solimp[q]) == imp for q in pairs]]
            solref, realised = realise(base, np.array(ref), np.array(imp), e)
            pair_solref[ids[:, None], sel[None, :]] = solref[:, None, :]
        pool.record("restitution_feet", ids, realised)
