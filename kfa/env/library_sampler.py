"""Episode starts over a motion library: a clip (``clip_sampler`` plugin), then a frame within it
(the ``sampler`` plugin, one instance per clip, so BeyondMimic's bins and the low-kinetic-energy
weights are kept per clip). Frames in and out are global indices of the reference store
(kfa.env.reference); the frame samplers see their clip's local frames.

Frame samplers update every control step; in a library a clip without failures in a step is not
called: its idle steps are counted and handed over at once (``update_idle(k)``, the same as k
``update`` calls with no failure; a sampler without it gets those k calls) before the clip is next
updated, sampled or read.

Clip samplers (``kfa/plugins/clip_sampler/``) derive from :class:`ClipSampler`: built as
``cls(params, clip_frames, clip_weights, fps, rng)`` (``clip_frames`` (K,) frames per clip at the
control rate ``fps``, ``clip_weights`` (K,) the manifest's weights), they define
``probabilities()`` and may adapt in ``episodes_ended(clips, failed, progress)``, which sees every
ended training episode: its clip, whether a termination ended it (a failure, not a time-out or the
clip's end), and ``progress`` in [0, 1], the share of the frames it could have tracked (from its
start frame to the clip's end, at most the episode length) that it did track.

A library of one clip uses the frame sampler alone, with the stream it always had: single-clip
runs draw exactly the frames they drew before libraries existed.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import numpy as np

from kfa.env.reference import Reference
from kfa.registry import REGISTRY, Choice


class ClipSampler(ABC):
    """The base of clip samplers (module doc): counts each clip's ended and failed episodes and
    draws clips with ``probabilities()``, which a subclass defines."""

    def __init__(self, params, clip_frames: np.ndarray, clip_weights: np.ndarray, fps: float,
                 rng: np.random.Generator) -> None:
        self.p = params
        self.clip_frames = np.asarray(clip_frames, dtype=int)
        self.manifest_weights = np.asarray(clip_weights, dtype=float)
        self.num_clips = len(self.clip_frames)
        self.rng = rng
        self.episodes = np.zeros(self.num_clips, dtype=np.int64)
        self.failures = np.zeros(self.num_clips, dtype=np.int64)

    @abstractmethod
    def probabilities(self) -> np.ndarray:
        """(K,) the probability of each clip, summing to 1."""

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


class LibrarySampler:
    """Clip, then frame. ``sample(n)`` → (n,) global frames; ``update(failed_frames)`` routes each
    failure to its clip's frame sampler; ``episodes_ended`` feeds the clip sampler."""

    def __init__(self, sampler: Choice, clip_sampler: Choice | None, ref: Reference, clip_weights: Any, fps: float,
                 rng: np.random.Generator) -> None:
        self.ref = ref
        self.single = ref.num_clips == 1
        plugin, params = sampler
        if self.single:
            self.frames = [plugin.obj(params, ref.num_frames, fps, rng, reference=ref)]
            self.clips = None
            return
        streams = rng.spawn(ref.num_clips + 1)
        self.frames = [plugin.obj(params, int(ref.clip_frames[c]), fps, streams[c], reference=ref.clip(c))
                       for c in range(ref.num_clips)]
        cplugin, cparams = clip_sampler or REGISTRY.named("clip_sampler", {"name": "uniform"}, "clip_sampler")
        weights = np.ones(ref.num_clips) if clip_weights is None else np.asarray(clip_weights, dtype=float)
        self.clips = cplugin.obj(cparams, ref.clip_frames, weights, fps, streams[-1])
        self.clip_sampler_name = cplugin.name
        self.idle = np.zeros(ref.num_clips, dtype=np.int64)

    def _flush(self, c: int) -> None:
        """Hand clip ``c``'s frame sampler its idle steps."""
        k = int(self.idle[c])
        if k:
            self.idle[c] = 0
            idle = getattr(self.frames[c], "update_idle", None)
            if idle is not None:
                idle(k)
            else:
                for _ in range(k):
                    self.frames[c].update(np.zeros(0, dtype=int))

    def __getattr__(self, name: str) -> Any:
        """With one clip, the frame sampler's own attributes (``probabilities``, ``anchors``, ...)."""
        frames = self.__dict__.get("frames")
        if self.__dict__.get("single") and frames:
            return getattr(frames[0], name)
        raise AttributeError(f"{type(self).__name__} has no attribute {name!r}")

    def sample(self, n: int) -> np.ndarray:
        """(n,) global start frames."""
        if self.single:
            return self.frames[0].sample(n)
        clips = self.clips.sample(n)
        out = np.empty(n, dtype=int)
        for c in np.unique(clips):  # one call per distinct clip among the starts, not per env
            sel = clips == c
            self._flush(c)
            out[sel] = self.ref.clip_start[c] + self.frames[c].sample(int(sel.sum()))
        return out

    def update(self, failed_frames: np.ndarray) -> None:
        """Called every control step with the global frames at which episodes failed."""
        failed_frames = np.asarray(failed_frames, dtype=int)
        if self.single:
            self.frames[0].update(failed_frames)
            return
        self.idle += 1
        if not failed_frames.size:
            return
        clips = self.ref.clip_of(failed_frames)
        local = failed_frames - self.ref.clip_start[clips]
        for c in np.unique(clips):  # the clips with failures this step
            self.idle[c] -= 1
            self._flush(c)
            self.frames[c].update(local[clips == c])

    def episodes_ended(self, clips: np.ndarray, failed: np.ndarray, progress: np.ndarray) -> None:
        if self.clips is not None and len(clips):
            self.clips.episodes_ended(np.asarray(clips, dtype=int), failed, progress)

    def stats(self) -> dict[str, float]:
        """The frame sampler's log (one clip); a library's: the clip sampler's (``ClipSampler/*``)
        and the frame sampler's of the most likely clip (``Sampler/top_clip/*``)."""
        if self.single:
            stats = getattr(self.frames[0], "stats", None)
            return stats() if stats is not None else {}
        out = self.clips.stats()
        top = int(np.argmax(self.clips.probabilities()))
        frame_stats = getattr(self.frames[top], "stats", None)
        if frame_stats is not None:
            self._flush(top)
            out.update({f"Sampler/top_clip/{k.split('/', 1)[-1]}": v for k, v in frame_stats().items()})
        return out

    @property
    def has_snapshot(self) -> bool:
        return self.clips is not None or hasattr(self.frames[0], "snapshot")

    def snapshot(self) -> dict:
        """The frame sampler's snapshot (one clip), or the clip sampler's with every clip's name,
        frames and frame-sampler snapshot (a library)."""
        if self.single:
            return self.frames[0].snapshot()
        for c in range(len(self.frames)):
            self._flush(c)
        frames = [s.snapshot() if hasattr(s, "snapshot") else None for s in self.frames]
        return {"sampler": "library", "clip_sampler": self.clip_sampler_name, "clips": list(self.ref.clip_names),
                "clip_frames": self.ref.clip_frames.tolist(), **self.clips.snapshot(), "frame_samplers": frames}
