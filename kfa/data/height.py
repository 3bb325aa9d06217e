"""Root height drift correction with parabolic jump reconstruction (method.md §1.2, Algorithm 1).

Heights are world z (m); P(t) is the root height, G(t) = P(t) − z_min(q_t) the "grounded
candidate" (root height that puts the lowest point on the floor z = 0). z_min shifts with the root,
so the candidate check of Algorithm 1 line 8 (z_min(q̃_t) ≥ 0) always holds and the final guard
(line 6 of §1.2) is P̂ ← max(P̂, G). Every step is vectorised except the loop over maxima.

Presets (``HeightParams.preset``):
- ``kfa`` (default): collision-geometry ground, every contact frame grounded (airborne frames from
  :mod:`kfa.data.classify`), |Ṗ| > τ propagation inside flights, parabola from apex to touchdown,
  automatic jump/squat decision.
- ``paper``: Algorithm 1 as printed: lowest body origin, grounding at local minima only,
  Ṗ > τ (signed), parabola from a maximum to the next minimum, automatic decision.
- ``authors``: the authors' script: as ``paper`` but no threshold and no automatic decision
  (explicit ``skip`` set only).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from scipy.signal import find_peaks

from kfa.data.classify import ContactParams, airborne_mask
from kfa.motion.ground import GROUND_MODES, GroundHeights
from kfa.motion.motion import Motion

TAU_MODES = ("abs", "signed", "none")
GROUND_AT = ("contact", "minima")
LANDING = ("contact", "minimum")
EPS = 1e-9  # m: heights closer than this are equal (float noise of the propagation)
FLOOR_TREND_WARN = 0.05  # m: a floor trend above this is reported (fix-height assumes flat ground)


@dataclass
class HeightParams:
    """tau: velocity threshold (m/s; compared with Ṗ·fps). tau_mode: "abs" propagates Ṗ when
    |Ṗ| > τ, "signed" when Ṗ > τ (paper's formula), "none" always (authors' script). gravity: m/s².
    skip: frame indices removed from the extrema sets. auto_skip: a maximum–minimum pair is a jump
    only if the robot is airborne in between. ground: z_min from the "collision" geometry or the
    "bodies" origins. ground_at: reset P̂ to G at every "contact" frame or only at local "minima".
    landing: the parabola ends at the touchdown frame ("contact") or at the next minimum
    ("minimum"). prominence: m, minimal prominence of an extremum (0: every strict local
    extremum). contact: the airborne test."""

    tau: float = 0.05
    tau_mode: str = "abs"
    gravity: float = 9.81
    skip: tuple[int, ...] = ()
    auto_skip: bool = True
    ground: str = "collision"
    ground_at: str = "contact"
    landing: str = "contact"
    prominence: float = 0.03
    contact: ContactParams = field(default_factory=ContactParams)

    @classmethod
    def preset(cls, name: str, **overrides) -> "HeightParams":
        presets = {
            "kfa": {},
            "paper": dict(tau_mode="signed", ground="bodies", ground_at="minima", landing="minimum", prominence=0.0),
            "authors": dict(tau_mode="none", ground="bodies", ground_at="minima", landing="minimum", prominence=0.0,
                            auto_skip=False),
        }
        if name not in presets:
            raise ValueError(f"unknown preset {name!r}; known: {sorted(presets)}")
        return cls(**{**presets[name], **overrides})

    def check(self) -> None:
        for key, allowed in (("tau_mode", TAU_MODES), ("ground", GROUND_MODES), ("ground_at", GROUND_AT),
                             ("landing", LANDING)):
            if getattr(self, key) not in allowed:
                raise ValueError(f"{key} must be one of {allowed}, got {getattr(self, key)!r}")
        if self.tau < 0 or self.gravity <= 0 or self.prominence < 0:
            raise ValueError("tau and prominence must be >= 0 and gravity > 0")
        self.contact.check()


@dataclass
class HeightResult:
    """motion: corrected clip. P, P_hat: (T,) root height before/after (m). maxima, minima:
    extrema used; skipped: extrema removed by the skip set or pairs judged not to be jumps (their
    maximum); jumps: (K, 2) frames (t_s, t_e) of each parabola; airborne: (T,) bool (input clip);
    heights: floor clearances of the corrected clip."""

    motion: Motion
    P: np.ndarray
    P_hat: np.ndarray
    maxima: np.ndarray
    minima: np.ndarray
    skipped: np.ndarray
    jumps: np.ndarray
    airborne: np.ndarray
    heights: GroundHeights


def _extrema(P: np.ndarray, prominence: float) -> tuple[np.ndarray, np.ndarray]:
    prom = prominence if prominence > 0 else None
    return find_peaks(P, prominence=prom)[0], find_peaks(-P, prominence=prom)[0]


def _gate(dP: np.ndarray, tau: float, mode: str) -> np.ndarray:
    if mode == "none":
        return dP
    keep = np.abs(dP) > tau if mode == "abs" else dP > tau
    return np.where(keep, dP, 0.0)


def _propagate(G: np.ndarray, inc: np.ndarray, reset: np.ndarray) -> np.ndarray:
    """P̂(t) = G(t) where ``reset``, else P̂(t−1) + inc(t−1) (Algorithm 1, lines 5–13)."""
    C = np.concatenate([[0.0], np.cumsum(inc)])
    last = np.maximum.accumulate(np.where(reset, np.arange(G.size), 0))
    return G[last] + C - C[last]


def fix_height(motion: Motion, heights: GroundHeights, params: HeightParams | None = None) -> HeightResult:
    """Algorithm 1 on ``motion`` given its floor clearances ``heights`` (from ``ground_heights``)."""
    p = params or HeightParams()
    p.check()
    T = motion.num_frames
    P = motion.root_pos[:, 2].astype(float)
    G = P - heights.zmin(p.ground)
    air = airborne_mask(heights, motion.fps, p.contact)

    maxima, minima = _extrema(P, p.prominence)
    skip = np.asarray(sorted(set(int(s) for s in p.skip)), dtype=int)
    skipped = [s for s in skip if s in set(maxima) | set(minima)]
    maxima, minima = np.setdiff1d(maxima, skip), np.setdiff1d(minima, skip)

    reset = np.zeros(T, bool)
    if p.ground_at == "minima":
        reset[minima] = True
    else:
        reset[~air] = True
    reset[0] = True
    P_hat = _propagate(G, _gate(np.diff(P), p.tau / motion.fps, p.tau_mode), reset)

    jumps = []
    for ts in maxima:
        after = minima[minima > ts]
        after = after[P_hat[ts] > P_hat[after] + EPS]
        if after.size == 0:
            continue
        te = int(after[0])
        flight = np.flatnonzero(air[ts + 1:te]) + ts + 1
        if p.auto_skip and flight.size == 0:
            skipped.append(int(ts))
            continue
        if p.landing == "contact" and flight.size:
            grounded = np.flatnonzero(~air[flight[0]:te]) + flight[0]
            te = int(grounded[0]) if grounded.size else te
        y0, y1 = P_hat[ts], P_hat[te]
        if y0 <= y1 + EPS or te - ts < 2:
            continue
        n = te - ts - 1
        tf = np.sqrt(2.0 * (y0 - y1) / p.gravity)
        k = np.arange(1, n + 1)
        P_hat[ts + 1:te] = y0 - 0.5 * p.gravity * (k / (n + 1) * tf) ** 2
        jumps.append((int(ts), te))

    P_hat = np.maximum(P_hat, G)
    root = motion.root_pos.copy()
    root[:, 2] = P_hat
    out = replace(motion, root_pos=root, meta={**motion.meta, "fix_height": "applied"})
    return HeightResult(out, P, P_hat, maxima, minima, np.array(sorted(skipped), dtype=int),
                        np.array(jumps, dtype=int).reshape(-1, 2), air, heights.shifted(P_hat - P))


def floor_trend(lowest: np.ndarray, airborne: np.ndarray, fps: float, window: float = 1.0,
                quantile: float = 0.1) -> float:
    """Rise (m, signed) of the floor under the robot over the clip: the ``quantile`` of the lowest
    point over the last ``window`` s of supported (non-airborne) frames minus the same over the
    first ``window`` s.

    ``lowest``: (T,) lowest collision point (world z) of the input clip; ``airborne``: (T,) bool.
    The floor is the lower envelope of the lowest point while the robot is supported. A low
    quantile instead of the minimum ignores per-frame jitter (it cancels between the ends) and
    short downward spikes (penetrating landings, capture glitches: up to 10 % of a window's
    frames); flights are left out. Comparing the ends gives a climb's full rise, which a straight
    line fitted to a climb between flat stretches would overstate. A flat floor gives ≈ 0; a
    slope, stairs or a drift gives its rise between the two windows.
    """
    z = np.asarray(lowest, float)[~np.asarray(airborne, bool)]
    n = min(max(3, int(round(window * fps))), z.size // 2)
    if n < 1:
        return 0.0
    return float(np.quantile(z[-n:], quantile) - np.quantile(z[:n], quantile))


def floor_trend_message(res: HeightResult, threshold: float = FLOOR_TREND_WARN) -> str | None:
    """A one-line warning when the input's supported lowest point trends by more than ``threshold``
    m (see :func:`floor_trend`), else None."""
    rise = floor_trend(res.heights.shifted(res.P - res.P_hat).lowest, res.airborne, res.motion.fps)
    if abs(rise) <= threshold:
        return None
    return (f"the supported lowest point {'rises' if rise > 0 else 'falls'} by {abs(rise):.2f} m over the clip "
            f"(slope, stairs or drift?); fix-height assumes a flat floor at z = 0 and removes it")


__all__ = ["HeightParams", "HeightResult", "TAU_MODES", "GROUND_AT", "LANDING", "FLOOR_TREND_WARN", "fix_height",
           "floor_trend", "floor_trend_message"]
