"""Re-weighting by failure (ProtoMotions-style): every clip starts at weight 1 (times its manifest
weight with ``use_manifest_weights``); an ended episode multiplies its clip's weight by
``decay``^u when it did not fail and divides it by ``decay``^u when it failed; the weights are
then rescaled to mean 1 (only their ratios matter) and clipped to [``floor``/K, ``ceiling``];
p(c) = w_c / Σ w.

ProtoMotions evaluates every clip alike; kfa learns from training episodes instead, and a clip
drawn with probability p_c ends a share p_c of them. So each episode counts u = 1 / (K · p_c) at
the probabilities it was drawn with: every clip then gets the same expected number of updates
per step whatever its weight, and a clip's weight moves with its failure share, not with how
often it is drawn (without that, a clip that fails soonest ends the most episodes and takes every
start). Where clips fail alike the weights stay equal in expectation but random-walk apart by
chance (sampled episodes, multiplicative steps), within the floor and ceiling; ``duration_adaptive``
averages instead. kfa's constants: decay
0.82 and floor 1/K as ProtoMotions; the ceiling (20 × the mean weight) is kfa's."""

from dataclasses import dataclass

import numpy as np

from kfa.env.library_sampler import ClipSampler
from kfa.ranges import ranged
from kfa.registry import register


@dataclass
class Params:
    decay: float = ranged(0.82, gt=0, lt=1)  # × on success, ÷ on failure
    floor: float = ranged(1.0, gt=0)  # weights stay >= floor / K (the mean weight is 1)
    ceiling: float = ranged(20.0, gt=0)  # ... and <= ceiling
    use_manifest_weights: bool = False  # start from the manifest's weights instead of 1


@register("clip_sampler", "failure_adaptive", params=Params)
class FailureAdaptiveClips(ClipSampler):
    """ProtoMotions-style multiplicative re-weighting of clips by the episodes that fail on them."""

    def __init__(self, params: Params, clip_frames, clip_weights, fps, rng) -> None:
        super().__init__(params, clip_frames, clip_weights, fps, rng)
        self.weights = self.manifest_weights.copy() if params.use_manifest_weights else np.ones(self.num_clips)
        self._normalise()

    def _normalise(self) -> None:
        self.weights /= self.weights.mean()
        np.clip(self.weights, self.p.floor / self.num_clips, max(self.p.ceiling, self.p.floor / self.num_clips),
                out=self.weights)

    def probabilities(self) -> np.ndarray:
        return self.weights / self.weights.sum()

    def episodes_ended(self, clips: np.ndarray, failed: np.ndarray, progress: np.ndarray) -> None:
        u = 1.0 / (self.num_clips * self.probabilities()[clips])  # the draw probability undone
        super().episodes_ended(clips, failed, progress)
        net = np.zeros(self.num_clips)
        np.add.at(net, clips, u * np.where(np.asarray(failed, dtype=bool), -1.0, 1.0))  # successes − failures
        self.weights *= self.p.decay ** net
        self._normalise()

    def snapshot(self) -> dict:
        return {**super().snapshot(), "weights": self.weights.tolist()}
