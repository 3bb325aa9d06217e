"""What every clip sampler shares: drawing clips from ``probabilities()`` and its log and snapshot.

A clip sampler is built as ``cls(params, clip_frames, clip_weights, fps, rng)``: ``clip_frames``
(K,) frames per clip at the control rate ``fps``, ``clip_weights`` (K,) the manifest's weights.
``episodes_ended(clips, failed, progress)`` sees every ended training episode: its clip, whether
a termination ended it (a failure, not a time-out or the clip's end), and ``progress`` in [0, 1],
the share of the frames it could have tracked (from its start frame to the clip's end, at most
the episode length) that it did track."""

from __future__ import annotations

import numpy as np


class ClipSampler:
    def __init__(self, params, clip_frames: np.ndarray, clip_weights: np.ndarray, fps: float,
                 rng: np.random.Generator) -> None:
        self.p = params
        self.clip_frames = np.asarray(clip_frames, dtype=int)
        self.manifest_weights = np.asarray(clip_weights, dtype=float)
        self.num_clips = len(self.clip_frames)
        self.rng = rng
        self.episodes = np.zeros(self.num_clips, dtype=np.int64)
        self.failures = np.zeros(self.num_clips, dtype=np.int64)

    def probabilities(self) -> np.ndarray:
        raise NotImplementedError

    def sample(self, n: int) -> np.ndarray:
        """(n,) clip indices drawn with ``probabilities()``."""
        return self.rng.choice(self.num_clips, size=n, p=self.probabilities())

    def episodes_ended(self, clips: np.ndarray, failed: np.ndarray, progress: np.ndarray) -> None:
        """Count the ended episodes per clip (subclasses adapt their weights too)."""
        np.add.at(self.episodes, clips, 1)
        np.add.at(self.failures, clips, np.asarray(failed, dtype=np.int64))

    def failure_rate(self) -> np.ndarray:
        """(K,) share of each clip's ended episodes that failed (NaN: none ended yet)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(self.episodes > 0, self.failures / np.maximum(self.episodes, 1), np.nan)

    def stats(self) -> dict[str, float]:
        prob = self.probabilities()
        entropy = -np.sum(prob * np.log(prob + 1e-12)) / np.log(max(self.num_clips, 2))
        return {"ClipSampler/entropy": float(entropy), "ClipSampler/max_prob": float(prob.max()),
                "ClipSampler/top_clip": float(np.argmax(prob))}

    def snapshot(self) -> dict:
        """Clip probabilities, episodes and failure rates (for sampler.json and its plot)."""
        rate = self.failure_rate()
        return {"probabilities": self.probabilities().tolist(), "episodes": self.episodes.tolist(),
                "failure_rate": [None if np.isnan(r) else float(r) for r in rate]}
