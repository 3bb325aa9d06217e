"""Re-weighting by failure (ProtoMotions-style): every clip starts at weight 1 (times its manifest
weight with ``use_manifest_weights``); each ended episode multiplies its clip's weight by
``decay`` when it did not fail and divides it by ``decay`` when it failed; weights are clipped to
[``floor``/K, ``ceiling``] and p(c) = w_c / Σ w. With decay 0.82 a clip that fails twice as often
as it succeeds doubles its weight in about 3.5 failures net. kfa's constants: decay 0.82 and
floor 1/K as ProtoMotions; the ceiling (100) is kfa's, so that one clip cannot take every start."""

from dataclasses import dataclass

import numpy as np

from kfa.env.library_sampler import ClipSampler
from kfa.ranges import ranged
from kfa.registry import register


@dataclass
class Params:
    decay: float = ranged(0.82, gt=0, lt=1)  # × on success, ÷ on failure
    floor: float = ranged(1.0, gt=0)  # weights stay >= floor / K
    ceiling: float = ranged(100.0, gt=0)  # ... and <= ceiling
    use_manifest_weights: bool = False  # start from the manifest's weights instead of 1


@register("clip_sampler", "failure_adaptive", params=Params)
class FailureAdaptiveClips(ClipSampler):
    def __init__(self, params: Params, clip_frames, clip_weights, fps, rng) -> None:
        super().__init__(params, clip_frames, clip_weights, fps, rng)
        self.weights = self.manifest_weights.copy() if params.use_manifest_weights else np.ones(self.num_clips)
        self._clip()

    def _clip(self) -> None:
        np.clip(self.weights, self.p.floor / self.num_clips, max(self.p.ceiling, self.p.floor / self.num_clips),
                out=self.weights)

    def probabilities(self) -> np.ndarray:
        return self.weights / self.weights.sum()

    def episodes_ended(self, clips: np.ndarray, failed: np.ndarray, progress: np.ndarray) -> None:
        super().episodes_ended(clips, failed, progress)
        net = np.zeros(self.num_clips)
        np.add.at(net, clips, np.where(np.asarray(failed, dtype=bool), -1.0, 1.0))  # successes − failures
        self.weights *= self.p.decay ** net
        self._clip()

    def snapshot(self) -> dict:
        return {**super().snapshot(), "weights": self.weights.tolist()}
