"""Adaptive by tracked duration: each clip keeps an EMA u_c of 1 − progress over its ended
episodes (progress: the share of the frames an episode could have tracked that it did; u starts
at 1, nothing known yet); p(c) ∝ u_c + ``epsilon``, mixed with ``uniform_ratio`` of uniform. Clips
whose episodes end early get more starts; a clip tracked to its end keeps only the ε and uniform
share. An update of m episodes of one clip at once is m EMA steps towards their mean."""

from dataclasses import dataclass

import numpy as np

from kfa.env.library_sampler import ClipSampler
from kfa.ranges import ranged
from kfa.registry import register


@dataclass
class Params:
    alpha: float = ranged(0.05, gt=0, le=1)  # EMA rate per ended episode
    epsilon: float = ranged(0.01, ge=0)
    uniform_ratio: float = ranged(0.1, ge=0, le=1)


@register("clip_sampler", "duration_adaptive", params=Params)
class DurationAdaptiveClips(ClipSampler):
    def __init__(self, params: Params, clip_frames, clip_weights, fps, rng) -> None:
        super().__init__(params, clip_frames, clip_weights, fps, rng)
        self.untracked = np.ones(self.num_clips)

    def probabilities(self) -> np.ndarray:
        w = self.untracked + self.p.epsilon
        prob = w / w.sum() if w.sum() > 0 else np.full(self.num_clips, 1.0 / self.num_clips)
        return (1 - self.p.uniform_ratio) * prob + self.p.uniform_ratio / self.num_clips

    def episodes_ended(self, clips: np.ndarray, failed: np.ndarray, progress: np.ndarray) -> None:
        super().episodes_ended(clips, failed, progress)
        clips = np.asarray(clips, dtype=int)
        m = np.bincount(clips, minlength=self.num_clips)
        total = np.bincount(clips, weights=1.0 - np.clip(progress, 0.0, 1.0), minlength=self.num_clips)
        seen = m > 0
        keep = (1.0 - self.p.alpha) ** m[seen]
        self.untracked[seen] = keep * self.untracked[seen] + (1.0 - keep) * total[seen] / m[seen]

    def snapshot(self) -> dict:
        return {**super().snapshot(), "untracked": self.untracked.tolist()}
