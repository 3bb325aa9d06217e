"""t0 ~ U{0 .. T−1}: every reference frame equally likely."""

from dataclasses import dataclass

import numpy as np

from kfa.registry import register


@dataclass
class Params:
    pass


@register("sampler", "uniform", params=Params)
class UniformSampler:
    def __init__(self, params: Params, num_frames: int, fps: float, rng: np.random.Generator,
                 reference=None) -> None:
        self.num_frames = num_frames
        self.rng = rng

    def sample(self, n: int) -> np.ndarray:
        return self.rng.integers(0, self.num_frames, size=n)

    def update(self, failed_frames: np.ndarray) -> None:
        """Called every step with the frames at which episodes failed (unused)."""

    def stats(self) -> dict[str, float]:
        return {}

    def update_idle(self, steps: int) -> None:
        """``steps`` updates without a failure (unused)."""
