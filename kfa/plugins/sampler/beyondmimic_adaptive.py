"""BeyondMimic's adaptive sampler: frames grouped into bins of ≈ ``bin_s`` seconds; every step the
failure counts c of the bins where episodes failed enter an EMA b ← (1−α)b + α·c; bins are drawn
with p ∝ kernel-smoothed (b + ε), mixed with ``uniform_ratio`` of uniform, then a frame uniformly
inside the bin. The kernel looks forward, as BeyondMimic's: bin i gets Σ_k λ^k·(b + ε)[i + k]
(k < ``kernel_size``, the last bin repeated past the end), so episodes start ahead of the frames
where they fail."""

from dataclasses import dataclass

import numpy as np

from kfa.ranges import ranged
from kfa.registry import register


@dataclass
class Params:
    bin_s: float = ranged(1.0, gt=0, unit="s")
    alpha: float = ranged(0.001, ge=0, le=1)
    epsilon: float = ranged(0.001, ge=0)
    uniform_ratio: float = ranged(0.1, ge=0, le=1)
    kernel_size: int = ranged(1, ge=1)  # kernel length in bins (1: no smoothing, BeyondMimic's default)
    kernel_lambda: float = ranged(0.8, ge=0, le=1)  # weight λ^k of the bin k steps later


@register("sampler", "beyondmimic_adaptive", params=Params)
class AdaptiveSampler:
    def __init__(self, params: Params, num_frames: int, fps: float, rng: np.random.Generator,
                 reference=None) -> None:
        self.p = params
        self.num_frames = num_frames
        self.rng = rng
        self.bin_len = max(1, int(round(params.bin_s * fps)))
        self.num_bins = int(np.ceil(num_frames / self.bin_len))
        self.failures = np.zeros(self.num_bins)
        self.kernel = params.kernel_lambda ** np.arange(max(1, params.kernel_size))
        self.kernel /= self.kernel.sum()

    def probabilities(self) -> np.ndarray:
        b = self.failures + self.p.epsilon
        padded = np.concatenate([b, np.full(len(self.kernel) - 1, b[-1])])
        smooth = np.correlate(padded, self.kernel, mode="valid")  # smooth[i] = Σ_k w_k b[i + k]
        prob = smooth / smooth.sum()
        return (1 - self.p.uniform_ratio) * prob + self.p.uniform_ratio / self.num_bins

    def sample(self, n: int) -> np.ndarray:
        bins = self.rng.choice(self.num_bins, size=n, p=self.probabilities())
        start = bins * self.bin_len
        length = np.minimum(self.bin_len, self.num_frames - start)
        return start + (self.rng.random(n) * length).astype(int)

    def update(self, failed_frames: np.ndarray) -> None:
        counts = np.bincount(np.asarray(failed_frames, dtype=int) // self.bin_len, minlength=self.num_bins)
        self.failures = (1 - self.p.alpha) * self.failures + self.p.alpha * counts[: self.num_bins]

    def update_idle(self, steps: int) -> None:
        """``steps`` updates without a failure at once (the EMA decays by (1 − α)^steps)."""
        self.failures *= (1 - self.p.alpha) ** int(steps)

    def stats(self) -> dict[str, float]:
        prob = self.probabilities()
        entropy = -np.sum(prob * np.log(prob + 1e-12)) / np.log(max(self.num_bins, 2))
        return {"Sampler/entropy": float(entropy), "Sampler/top_bin": float(np.argmax(prob))}

    def snapshot(self) -> dict:
        """Bin start frames, sampling probabilities and failure EMA (for sampler.json / plot)."""
        return {"sampler": "beyondmimic_adaptive", "frames": (np.arange(self.num_bins) * self.bin_len).tolist(),
                "weights": self.probabilities().tolist(), "failures": self.failures.tolist()}
