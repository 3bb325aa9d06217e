"""The evaluation settings (``eval`` and ``eval.push`` in the config) and the policy type trials call."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any, Callable

import numpy as np

from kfa.errors import ParamError
from kfa.ranges import ranged
from kfa.registry import validate_params


def _numbers(name: str, value: Any, nonnegative: bool = True) -> list[float]:
    ok = isinstance(value, (list, tuple)) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
    if not ok:
        raise ParamError(name, f"expected a list of numbers, got {value!r}")
    if nonnegative and any(v < 0 for v in value):
        raise ParamError(name, f"expected numbers >= 0, got {list(value)}")
    return [float(v) for v in value]


@dataclass
class PushEvalConfig:
    """``eval.push``: push trials. Every (magnitude, direction) pair is one trial that starts
    exactly on the reference at ``eval.start_frame``; at each of ``times_s`` (s after the start)
    ``magnitude`` m/s is added to the root's horizontal velocity, in ``direction`` (deg) from the
    robot's heading (0 forward, 90 left). A trial succeeds as a tracking trial does (the end of the
    evaluated clip without a failure) and has recovered when it did not fail before the first push
    nor within ``window_s`` after any push."""

    # lists of numbers, checked in __post_init__ (so that a bad element is reported with its key)
    magnitudes: Any = ranged(factory=list, ge=0, unit="m/s")  # empty: no push trials
    times_s: Any = ranged(factory=lambda: [2.0], ge=0, unit="s")  # s after the trial start
    directions_deg: Any = ranged(factory=lambda: [0.0, 90.0, 180.0, 270.0], unit="deg")  # from the heading, 90 = left
    window_s: float = ranged(2.0, gt=0, unit="s")  # s after each push without a failure: recovered

    def __post_init__(self) -> None:
        self.magnitudes = _numbers("magnitudes", self.magnitudes)
        self.times_s = _numbers("times_s", self.times_s)
        self.directions_deg = _numbers("directions_deg", self.directions_deg, nonnegative=False)
        if self.magnitudes and not (self.times_s and self.directions_deg):
            raise ParamError("times_s", "times_s and directions_deg need at least one value each when magnitudes are given")
        if not self.window_s > 0:
            raise ParamError("window_s", f"must be > 0 (s), got {self.window_s}")


@dataclass
class EvalConfig:
    num_trials: int = ranged(6, ge=1)
    init_noise_scale: float = ranged(0.5, ge=0)
    body_pos_threshold: float = ranged(0.5, gt=0, unit="m")
    ori_threshold: float = ranged(0.8, gt=0, unit="rad")
    start_frame: int = ranged(0, ge=0)  # and <= the clip's frames - 2, checked with the clip
    max_frames: int | None = ranged(None, ge=1)
    continue_after_failure: bool = False
    plot: bool = True
    video: bool = True  # GIF of trial 0 beside its reference (MuJoCo offscreen rendering)
    video_frames: int = ranged(150, ge=2)  # most frames per GIF (the trial is thinned to fit)
    recovery_trials: int = ranged(8, ge=0)  # held-out fallen (GRSI) starts; 0: no recovery trials
    recovery_seed: int = ranged(1_000_003, ge=0, lt=2**32)  # GRSI seed of the held-out states; training never uses it
    recovery_time_s: float = ranged(10.0, gt=0, unit="s")  # a trial must be back to tracking within this time
    recovery_hold_s: float = ranged(0.5, ge=0, unit="s")  # ... and stay there this long without a break
    recovered_termination: str = "bad_tracking"  # back to tracking: this termination (its default parameters) does not fire
    contact_force_threshold: float = ranged(8.0, ge=0, unit="N")  # a robot foot with more vertical contact force is in contact
    contact_height_threshold: float = ranged(0.03, ge=0, unit="m")  # a reference foot this close to the floor is in contact
    domain_rand: bool = False  # true: evaluation environments get the run's domain_rand events too
    push: Any = field(default_factory=lambda: asdict(PushEvalConfig()))  # push trials (PushEvalConfig; off: no magnitudes)
    clips: Any = "all"  # a motion library: all | N (clips drawn with the run's seed) | [clip names]; one clip: ignored

    def __post_init__(self) -> None:
        c = self.clips
        ok = c == "all" or (isinstance(c, int) and not isinstance(c, bool) and c >= 1) or \
            (isinstance(c, (list, tuple)) and len(c) > 0 and all(isinstance(n, str) for n in c))
        if not ok:
            raise ParamError("clips", f"expected all, a number >= 1 or a non-empty list of clip names, got {c!r}")
        if isinstance(c, tuple):
            self.clips = list(c)
        if not isinstance(self.push, PushEvalConfig):  # a config node: checked with its own key
            self.push = validate_params(PushEvalConfig, self.push, "eval.push")


Policy = Callable[[Any], np.ndarray]  # env → actions (N, J)



def evaluated_steps(cfg: EvalConfig, num_frames: int) -> int:
    """Control steps from ``start_frame`` to the last evaluated frame (the clip's end or ``max_frames``)."""
    last = num_frames - 1 if cfg.max_frames is None else min(num_frames - 1, cfg.start_frame + cfg.max_frames)
    return last - cfg.start_frame
