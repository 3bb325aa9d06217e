"""Low-kinetic-energy sampling (method.md §3, paper §4.2): E(t) = Σ_j |q̇_ref(t, j)| over the
reference joint velocities (rad/s, control-rate frames); anchors b_k are the local minima of E
(a flat run counts once, at its first frame; the last frame is never an anchor, and frame 0 is
one when E rises from it). Every anchor starts with weight 1; each episode that fails at reference
frame t_f raises the weight of its nearest preceding anchor k* = argmax{b_k ≤ t_f} (the first
anchor for a failure before it) by ``alpha``, clipped to [w_min, w_max]. Episodes start exactly at
an anchor drawn with p(b_k) = w_k / Σ w: calm frames, where a fallen robot can join the motion."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from kfa.errors import ConfigError, ParamError
from kfa.ranges import ranged
from kfa.registry import register


@dataclass
class Params:
    alpha: float = ranged(0.1, ge=0)  # weight added per failure
    w_min: float = ranged(1.0, gt=0)
    w_max: float = ranged(10.0, gt=0)
    history_every: int = ranged(500, ge=1)  # record the weights every this many update() calls (control steps)

    def __post_init__(self) -> None:
        if self.w_min <= 0:
            raise ParamError("w_min", f"must be > 0, got {self.w_min}")
        if self.w_min > self.w_max:
            raise ParamError("w_min", f"must be <= w_max, got w_min={self.w_min} > w_max={self.w_max}")
        if self.alpha < 0:
            raise ParamError("alpha", f"must be >= 0, got {self.alpha}")
        if self.history_every < 1:
            raise ParamError("history_every", f"must be >= 1, got {self.history_every}")


def kinetic_energy_proxy(joint_vel: np.ndarray) -> np.ndarray:
    """(T,) E(t) = Σ_j |q̇(t, j)| of reference joint velocities (T, J)."""
    return np.abs(joint_vel).sum(axis=-1)


def local_minima(energy: np.ndarray) -> np.ndarray:
    """Sorted frames of the local minima of ``energy`` (T,): runs of equal values count once, at
    their first frame; a run is a minimum when no neighbouring run is lower and at least one is
    higher. The last frame is excluded (an episode cannot start there)."""
    e = np.asarray(energy, dtype=float)
    if len(e) < 2:
        return np.zeros(1, dtype=int)
    starts = np.flatnonzero(np.concatenate([[True], e[1:] != e[:-1]]))
    vals = e[starts]
    left = np.concatenate([[np.inf], vals[:-1]])
    right = np.concatenate([vals[1:], [np.inf]])
    is_min = (vals < left) & (vals < right)
    frames = starts[is_min]
    frames = frames[frames < len(e) - 1]
    return frames if len(frames) else np.zeros(1, dtype=int)


@register("sampler", "low_kinetic_energy", params=Params)
class LowKineticEnergySampler:
    def __init__(self, params: Params, num_frames: int, fps: float, rng: np.random.Generator,
                 reference=None) -> None:
        if reference is None:
            raise ConfigError("sampler.name: low_kinetic_energy needs the reference motion's joint velocities")
        self.p = params
        self.rng = rng
        self.energy = kinetic_energy_proxy(reference.joint_vel)
        self.anchors = local_minima(self.energy)
        self.weights = np.ones(len(self.anchors))
        self.failures = np.zeros(len(self.anchors), dtype=int)
        self._updates = 0
        self.history: list[tuple[int, np.ndarray]] = [(0, self.weights.copy())]

    def probabilities(self) -> np.ndarray:
        return self.weights / self.weights.sum()

    def sample(self, n: int) -> np.ndarray:
        return self.anchors[self.rng.choice(len(self.anchors), size=n, p=self.probabilities())]

    def anchor_of(self, frames: np.ndarray) -> np.ndarray:
        """Index of the nearest preceding anchor of each frame (the first anchor before any)."""
        return np.maximum(np.searchsorted(self.anchors, np.asarray(frames, dtype=int), side="right") - 1, 0)

    def update(self, failed_frames: np.ndarray) -> None:
        """Called every control step with the reference frames at which episodes failed."""
        failed_frames = np.asarray(failed_frames, dtype=int)
        if failed_frames.size:
            k = self.anchor_of(failed_frames)
            np.add.at(self.weights, k, self.p.alpha)
            np.add.at(self.failures, k, 1)
            np.clip(self.weights, self.p.w_min, self.p.w_max, out=self.weights)
        self._updates += 1
        if self._updates % self.p.history_every == 0:
            self.history.append((self._updates, self.weights.copy()))

    def update_idle(self, steps: int) -> None:
        """``steps`` updates without a failure at once (the weights stay; the history records them)."""
        end, every = self._updates + int(steps), self.p.history_every
        for step in range((self._updates // every + 1) * every, end + 1, every):
            self.history.append((step, self.weights.copy()))
        self._updates = end

    def stats(self) -> dict[str, float]:
        prob = self.probabilities()
        entropy = -np.sum(prob * np.log(prob + 1e-12)) / np.log(max(len(prob), 2))
        return {"Sampler/entropy": float(entropy), "Sampler/num_anchors": float(len(self.anchors)),
                "Sampler/max_weight": float(self.weights.max()), "Sampler/mean_weight": float(self.weights.mean()),
                "Sampler/top_anchor_frame": float(self.anchors[int(np.argmax(self.weights))])}

    def snapshot(self) -> dict:
        """Anchor frames, weights, failure counts, E(t) and the weight history (for sampler.json / plot)."""
        return {"sampler": "low_kinetic_energy", "frames": self.anchors.tolist(),
                "weights": self.weights.tolist(), "failures": self.failures.tolist(),
                "energy": self.energy.tolist(),
                "history": [{"step": s, "weights": w.tolist()} for s, w in self.history]}
