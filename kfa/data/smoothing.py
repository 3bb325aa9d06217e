"""Savitzky–Golay smoothing of a motion (method.md §1.3).

Root position components and joint angles are filtered independently along time
(``scipy.signal.savgol_filter``, mode "interp"). The root orientation stays on the unit sphere:
body-frame rotation increments are accumulated into a continuous rotation-vector path u(t), which
is filtered, and each frame is corrected by q̃_t = q_t ⊗ exp(SG(u)_t − u_t), i.e. smoothed in the
tangent space around q_t itself (valid through full turns), then renormalised.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.signal import savgol_filter

from kfa.geometry import axis_angle_to_quat, quat_conj, quat_mul, quat_normalize, quat_to_axis_angle
from kfa.motion.motion import Motion

ROOT_QUAT_MODES = ("tangent", "none")


@dataclass
class SmoothParams:
    """window: frames, or None for ≈ T/10 (odd, ≥ order+2, ≤ T). order: polynomial order.
    piecewise: the authors' variant: segments split where |second difference of the root height|
    exceeds ``split_sigma`` standard deviations, each filtered with ``piecewise_window`` (forced odd
    like every window here: an even window would shift the signal by half a frame).
    root_quat: "tangent" (smoothed, unit length) or "none" (left as is). floor_guard: after
    smoothing, lift frames whose lowest collision point went below the floor (needs the robot)."""

    window: int | None = None
    order: int = 3
    piecewise: bool = False
    piecewise_window: int = 24
    split_sigma: float = 4.0
    root_quat: str = "tangent"
    floor_guard: bool = True

    def check(self) -> None:
        if self.root_quat not in ROOT_QUAT_MODES:
            raise ValueError(f"root_quat must be one of {ROOT_QUAT_MODES}, got {self.root_quat!r}")
        if self.order < 0 or (self.window is not None and self.window < 1) or self.piecewise_window < 1:
            raise ValueError("order must be >= 0 and windows >= 1 frame")


def adaptive_window(T: int, order: int = 3, window: int | None = None) -> int:
    """Window length (frames): ``window`` or ≈ T/10, forced odd, at least order+2, at most T."""
    w = int(round(T / 10)) if window is None else int(window)
    w = max(w, order + 2)
    if w % 2 == 0:
        w += 1
    if w > T:
        w = T if T % 2 else T - 1
    return w


def _savgol(x: np.ndarray, window: int, order: int) -> np.ndarray:
    """Filter along axis 0 (``window`` odd, ≤ len(x)); a window of 1 frame returns ``x``."""
    order = min(order, window - 1)
    if window < 2:
        return x.copy()
    return savgol_filter(x, window, order, axis=0, mode="interp")


def split_points(z: np.ndarray, sigma: float) -> np.ndarray:
    """Frames where |second difference of ``z``| exceeds ``sigma`` standard deviations."""
    d2 = np.abs(np.diff(z, 2))
    sd = d2.std()
    if sd == 0:
        return np.zeros(0, dtype=int)
    return np.flatnonzero(d2 > sigma * sd) + 1


def _filter(x: np.ndarray, params: SmoothParams, cuts: np.ndarray) -> np.ndarray:
    if not params.piecewise:
        return _savgol(x, adaptive_window(x.shape[0], params.order, params.window), params.order)
    bounds = np.concatenate([[0], cuts, [x.shape[0]]])
    return np.concatenate([_savgol(x[a:b], adaptive_window(b - a, params.order, params.piecewise_window), params.order)
                           for a, b in zip(bounds[:-1], bounds[1:]) if b > a], axis=0)


def _smooth_quat(q: np.ndarray, params: SmoothParams, cuts: np.ndarray) -> np.ndarray:
    delta = quat_to_axis_angle(quat_mul(quat_conj(q[:-1]), q[1:]))  # body-frame increments (rad)
    u = np.concatenate([np.zeros((1, 3)), np.cumsum(delta, axis=0)])
    return quat_normalize(quat_mul(q, axis_angle_to_quat(_filter(u, params, cuts) - u)))


def smooth(motion: Motion, params: SmoothParams | None = None, robot=None) -> Motion:
    """Smoothed copy of ``motion``; with ``robot`` and ``floor_guard``, no frame ends below the floor."""
    p = params or SmoothParams()
    p.check()
    cuts = split_points(motion.root_pos[:, 2], p.split_sigma) if p.piecewise else np.zeros(0, int)
    root_pos = _filter(motion.root_pos, p, cuts)
    joints = _filter(motion.joint_pos, p, cuts)
    quat = motion.root_quat if p.root_quat == "none" else _smooth_quat(motion.root_quat, p, cuts)
    out = replace(motion, root_pos=root_pos, root_quat=quat, joint_pos=joints,
                  meta={**motion.meta, "smooth": "savgol"})
    if robot is not None and p.floor_guard:
        out = floor_guard(robot, out)
    return out


def floor_guard(robot, motion: Motion) -> Motion:
    """Raise the root in frames whose lowest collision point is below z = 0 (m), by that depth."""
    from kfa.data.ground import ground_heights

    low = ground_heights(robot, motion.reorder(robot.joint_names)).lowest
    if np.all(low >= 0):
        return motion
    root = motion.root_pos.copy()
    root[:, 2] -= np.minimum(low, 0.0)
    return replace(motion, root_pos=root)


__all__ = ["SmoothParams", "ROOT_QUAT_MODES", "adaptive_window", "split_points", "smooth", "floor_guard"]
