"""Airborne frames and the Ground / Jump class of a clip (paper §3.1).

A frame is airborne when both feet are more than ``threshold`` above the floor (paper: "both feet
leave the ground") and, with ``support="any"`` (default), no other collision geometry is within it
either (a crawl on hands and knees is not a jump). Each such run is widened to the neighbouring
frames still above ``release`` (hysteresis: take-off and touchdown frames with a few cm of
clearance belong to the flight). Heights are first median-filtered over ``denoise`` frames
(jitter). A clip is "Jump" when it has an airborne run of
at least ``min_frames`` frames, else "Ground".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.ndimage import binary_opening, grey_opening, label, median_filter

from kfa.motion.ground import GroundHeights

SUPPORT_MODES = ("any", "feet")
FLOOR_MODES = ("local", "flat")


@dataclass
class ContactParams:
    """threshold: m above the floor; support: "any" or "feet" (see module doc); floor: "flat"
    (the plane z = 0) or "local" (morphological opening of the lowest point over ``window`` s:
    follows slow drift and slopes, removes excursions shorter than the window, i.e. flights);
    release: m, lower hysteresis threshold; min_frames: shortest airborne run that counts;
    denoise: median filter length (frames, 1 = off)."""

    threshold: float = 0.05
    release: float = 0.02
    support: str = "any"
    floor: str = "local"
    window: float = 1.0
    min_frames: int = 2
    denoise: int = 5

    def check(self) -> None:
        if self.support not in SUPPORT_MODES:
            raise ValueError(f"support must be one of {SUPPORT_MODES}, got {self.support!r}")
        if self.floor not in FLOOR_MODES:
            raise ValueError(f"floor must be one of {FLOOR_MODES}, got {self.floor!r}")
        if self.window <= 0 or self.min_frames < 1 or self.denoise < 1 or not 0 <= self.release <= self.threshold:
            raise ValueError("window must be > 0 s, min_frames and denoise >= 1, 0 <= release <= threshold")


def floor_level(lowest: np.ndarray, fps: float, params: ContactParams) -> np.ndarray:
    """(T,) floor height (m, world z) under the robot in each frame, from the (denoised) lowest point.

    The clip is extended at both ends by point reflection, so a drift keeps its slope there.
    """
    if params.floor == "flat":
        return np.zeros_like(lowest)
    size = max(3, int(round(params.window * fps)) | 1)
    n = min(size, lowest.size - 1)
    a, b = np.median(lowest[:5]), np.median(lowest[-5:])
    ext = np.concatenate([2 * a - lowest[n:0:-1], lowest, 2 * b - lowest[-2:-n - 2:-1]])
    return grey_opening(ext, size=size)[n:n + lowest.size]


def _denoise(x: np.ndarray, frames: int) -> np.ndarray:
    if frames <= 1:
        return x
    return median_filter(x, size=(frames,) + (1,) * (x.ndim - 1), mode="nearest")


def airborne_mask(heights: GroundHeights, fps: float, params: ContactParams | None = None) -> np.ndarray:
    """(T,) bool: frames in which the robot is off the floor (see module doc)."""
    params = params or ContactParams()
    params.check()
    lowest = _denoise(heights.lowest, params.denoise)
    floor = floor_level(lowest, fps, params)
    clearance = _denoise(heights.feet.min(axis=1), params.denoise) if params.support == "feet" else lowest
    clearance = clearance - floor
    high = clearance > params.threshold
    if params.min_frames > 1 and high.any():
        high = binary_opening(high, structure=np.ones(params.min_frames, bool))
    runs, _ = label(clearance > params.release)
    mask = np.isin(runs, np.unique(runs[high]))
    if params.floor == "local":
        mask = _refine(mask, high, clearance + floor, params.release)
    return mask


def _refine(mask: np.ndarray, high: np.ndarray, height: np.ndarray, release: float, k: int = 5) -> np.ndarray:
    """Re-extend each flight against a floor interpolated linearly between the median heights of
    the ``k`` contact frames on either side (a drifting floor is level only on average)."""
    out = np.zeros_like(mask)
    T = height.size
    for a, b in airborne_runs(mask):
        left = height[max(a - k, 0):a] if a > 0 else height[a:a + 1]
        right = height[b + 1:b + 1 + k] if b + 1 < T else height[b:b + 1]
        lo, hi = max(a - k, 0), min(b + 1 + k, T)
        t = np.arange(lo, hi)
        floor = np.interp(t, [a - 0.5 * (left.size + 1), b + 0.5 * (right.size + 1)], [np.median(left), np.median(right)])
        seg, _ = label(height[lo:hi] - floor > release)
        core = high[lo:hi]
        out[lo:hi] |= np.isin(seg, np.unique(seg[core & (seg > 0)]))
    return out


def airborne_runs(mask: np.ndarray) -> np.ndarray:
    """(K, 2) first and last frame of each run of True in ``mask``."""
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return np.stack([np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1], axis=1)


@dataclass
class Classification:
    """label: "Ground" or "Jump"; airborne_frames: count; longest_flight: s."""

    label: str
    airborne_frames: int
    longest_flight: float


def classify_heights(heights: GroundHeights, fps: float, params: ContactParams | None = None) -> Classification:
    mask = airborne_mask(heights, fps, params)
    runs = airborne_runs(mask)
    longest = float((runs[:, 1] - runs[:, 0] + 1).max() / fps) if len(runs) else 0.0
    return Classification("Jump" if mask.any() else "Ground", int(mask.sum()), longest)


__all__ = ["ContactParams", "Classification", "SUPPORT_MODES", "FLOOR_MODES", "floor_level",
           "airborne_mask", "airborne_runs", "classify_heights"]
