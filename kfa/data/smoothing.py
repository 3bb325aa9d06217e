"""Savitzky–Golay smoothing of a motion (method.md §1.3).

Root position components and joint angles are filtered independently along time
(``scipy.signal.savgol_filter``, mode "interp"). The root orientation stays on the unit sphere:
body-frame rotation increments are accumulated into a continuous rotation-vector path u(t), which
is filtered, and each frame is corrected by q̃_t = q_t ⊗ exp(SG(u)_t − u_t), i.e. smoothed in the
tangent space around q_t itself (valid through full turns), then renormalised.

Contact preservation (``keep_contact``, default): a filter rounds take-offs and landings and
averages a support frame with its neighbours, so frames that were on the floor float or sink
after it. The frames that were support frames in the input (lowest collision point within
``support_tol`` of z = 0) are put back on the floor by a root-height offset d(t): on support frames
d = −(lowest point of the smoothed pose), so the root height there follows the smoothed joints and
orientation (no input jitter comes back); in the frames in between (flights) d fades from the
boundary values to 0 within half a window (:func:`contact_offset`); finally no frame is left below
the floor. ``preset("paper")`` is the paper's plain filter with its ≈ T/10 window.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.signal import savgol_filter

from kfa.geometry import axis_angle_to_quat, quat_conj, quat_mul, quat_normalize, quat_to_axis_angle
from kfa.motion.ground import GroundHeights, ground_heights
from kfa.motion.kinematics import BodyPoses, body_poses
from kfa.motion.motion import Motion

ROOT_QUAT_MODES = ("tangent", "none")


@dataclass
class SmoothParams:
    """window: frames (forced odd, ≥ order+2, ≤ T), or None for ``window_s`` seconds; with both
    None, the paper's ≈ T/10. window_s: s, kfa's default 0.2 s (chosen by measurement, docs/data.md).
    order: polynomial order. piecewise: the authors' variant: segments split where |second
    difference of the root height| exceeds ``split_sigma`` standard deviations, each filtered with
    ``piecewise_window`` frames (forced odd like every window here: an even window would shift the
    signal by half a frame). root_quat: "tangent" (smoothed, unit length) or "none" (left as is).
    keep_contact: put the input's support frames back on the floor and lift any frame below it
    (needs the robot; module doc). support_tol: m, a frame of the input whose lowest collision point
    is within this of z = 0 is a support frame. floor_guard: with ``keep_contact`` off, still lift
    frames whose lowest point went below the floor (off by default: the plain filter)."""

    window: int | None = None
    window_s: float | None = 0.2
    order: int = 3
    piecewise: bool = False
    piecewise_window: int = 24
    split_sigma: float = 4.0
    root_quat: str = "tangent"
    keep_contact: bool = True
    support_tol: float = 0.01
    floor_guard: bool = False

    @classmethod
    def preset(cls, name: str, **overrides) -> "SmoothParams":
        """``kfa`` (the defaults), ``paper`` (≈ T/10 window, plain filter) or ``authors`` (paper's
        plain filter, piecewise)."""
        presets = {
            "kfa": {},
            "paper": dict(window_s=None, keep_contact=False),
            "authors": dict(window_s=None, keep_contact=False, piecewise=True),
        }
        if name not in presets:
            raise ValueError(f"unknown preset {name!r}; known: {sorted(presets)}")
        return cls(**{**presets[name], **overrides})

    def check(self) -> None:
        if self.root_quat not in ROOT_QUAT_MODES:
            raise ValueError(f"root_quat must be one of {ROOT_QUAT_MODES}, got {self.root_quat!r}")
        if self.order < 0 or (self.window is not None and self.window < 1) or self.piecewise_window < 1:
            raise ValueError("order must be >= 0 and windows >= 1 frame")
        if self.window_s is not None and not self.window_s > 0:
            raise ValueError(f"window_s must be > 0 s, got {self.window_s}")
        if not self.support_tol >= 0:
            raise ValueError(f"support_tol must be >= 0 m, got {self.support_tol}")

    def frames(self, T: int, fps: float) -> int:
        """The whole-clip window (frames) for a clip of ``T`` frames at ``fps``."""
        if self.window is None and self.window_s is not None:
            return adaptive_window(T, self.order, max(1, int(round(self.window_s * fps))))
        return adaptive_window(T, self.order, self.window)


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


def _pieces(x: np.ndarray, cuts: np.ndarray, window: int, order: int) -> np.ndarray:
    """Filter each piece between ``cuts`` (frame indices) on its own with ``window`` frames
    (shortened to the piece, forced odd); no cuts: the whole signal."""
    bounds = np.concatenate([[0], np.asarray(cuts, dtype=int), [x.shape[0]]])
    return np.concatenate([_savgol(x[a:b], adaptive_window(b - a, order, window), order)
                           for a, b in zip(bounds[:-1], bounds[1:]) if b > a], axis=0)


def contact_cuts(support: np.ndarray, min_gap: int = 3) -> np.ndarray:
    """Frames where a gap of at least ``min_gap`` non-support frames (a flight) starts or ends."""
    d = np.diff(np.concatenate([[1], support.astype(np.int8), [1]]))
    starts, ends = np.flatnonzero(d == -1), np.flatnonzero(d == 1)
    long = ends - starts >= min_gap
    cuts = np.concatenate([starts[long], ends[long]])
    return np.unique(cuts[(cuts > 0) & (cuts < support.size)])


def _rotvec_path(q: np.ndarray) -> np.ndarray:
    """(T, 3) continuous rotation-vector path u(t) (rad): the accumulated body-frame increments."""
    delta = quat_to_axis_angle(quat_mul(quat_conj(q[:-1]), q[1:]))
    return np.concatenate([np.zeros((1, 3)), np.cumsum(delta, axis=0)])


def _filtered(motion: Motion, cuts: np.ndarray, window: int, order: int,
              tangent: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Root position (T, 3), joints (T, J) and root orientation (T, 4, wxyz), filtered in one
    Savitzky–Golay call; the orientation in its tangent space (module doc), or left as it is
    without ``tangent``."""
    J = motion.joint_pos.shape[1]
    q = motion.root_quat
    u = _rotvec_path(q) if tangent else np.zeros((motion.num_frames, 0))
    f = _pieces(np.concatenate([motion.root_pos, motion.joint_pos, u], axis=1), cuts, window, order)
    quat = quat_normalize(quat_mul(q, axis_angle_to_quat(f[:, 3 + J:] - u))) if tangent else q
    return f[:, :3].copy(), f[:, 3:3 + J].copy(), quat


@dataclass
class Smoothed:
    """motion: the smoothed clip. poses, heights: its body poses (world) and floor clearances (m),
    when smoothing needed the robot (``keep_contact`` or ``floor_guard``), else None."""

    motion: Motion
    poses: BodyPoses | None = None
    heights: GroundHeights | None = None


def smooth(motion: Motion, params: SmoothParams | None = None, robot=None) -> Motion:
    """Smoothed copy of ``motion``. With ``robot``: ``keep_contact`` keeps the support frames on
    the floor and lifts any frame below it (the root height is then also filtered separately on
    each side of every take-off and landing, so a flight keeps its ballistic arc); ``floor_guard``
    alone only lifts. The window used (frames) is recorded in ``meta["smooth_window"]``."""
    return smooth_clip(motion, params, robot).motion


def smooth_clip(motion: Motion, params: SmoothParams | None = None, robot=None,
                low_before: np.ndarray | None = None) -> Smoothed:
    """:func:`smooth`, also returning the body poses and floor clearances of the result (one FK
    pass over the smoothed poses; the contact offset only shifts them). ``low_before``: (T,) lowest
    collision point (m, world z) of ``motion`` when already known, else one more FK pass."""
    p = params or SmoothParams()
    p.check()
    T = motion.num_frames
    if p.piecewise:
        window = p.piecewise_window
        cuts = split_points(motion.root_pos[:, 2], p.split_sigma)
    else:
        window, cuts = p.frames(T, motion.fps), np.zeros(0, int)
    window = adaptive_window(T, p.order, window)
    root_pos, joints, quat = _filtered(motion, cuts, window, p.order, p.root_quat == "tangent")
    keep = robot is not None and p.keep_contact
    if keep:
        low_before = _heights(robot, motion)[1].lowest if low_before is None else low_before
        z_cuts = np.union1d(cuts, contact_cuts(low_before <= p.support_tol))
        root_pos[:, 2] = _pieces(motion.root_pos[:, 2], z_cuts, window, p.order)
    out = replace(motion, root_pos=root_pos, root_quat=quat, joint_pos=joints,
                  meta={**motion.meta, "smooth": "savgol", "smooth_window": int(window)})
    if not keep and not (robot is not None and p.floor_guard):
        return Smoothed(out)
    poses, heights = _heights(robot, out)
    if keep:
        dz = contact_offset(low_before, heights.lowest, p.support_tol, window // 2)
    else:
        dz = np.maximum(0.0, -heights.lowest)
    out.root_pos[:, 2] += dz
    return Smoothed(out, poses.shifted(dz), heights.shifted(dz))


def _heights(robot, motion: Motion) -> tuple[BodyPoses, GroundHeights]:
    """Body poses (one FK pass) and floor clearances of ``motion``."""
    motion = motion.reorder(robot.joint_names)
    poses = body_poses(robot, motion)
    return poses, ground_heights(robot, motion, poses)


def contact_offset(low_before: np.ndarray, low_after: np.ndarray, support_tol: float, half_window: int) -> np.ndarray:
    """(T,) root-height offset (m) that puts the support frames of the input (``low_before`` ≤
    ``support_tol``) on the floor and no frame below it, given the lowest points (m, world z)
    before and after smoothing.

    On support frames d = −low_after. In a gap between support frames (a flight), d is the linear
    blend of the two boundary offsets, faded out by a raised cosine over ``half_window`` frames
    from each boundary: the filter only changed the motion within half a window of a take-off or
    landing, so the middle of a long flight keeps its filtered (ballistic) height.
    """
    T = low_after.size
    sup = low_before <= support_tol
    if not sup.any():
        return np.maximum(0.0, -low_after)
    idx = np.arange(T)
    on = -low_after
    prev = np.maximum.accumulate(np.where(sup, idx, -1))
    nxt = np.minimum.accumulate(np.where(sup, idx, T)[::-1])[::-1]
    left, right = np.where(prev >= 0, prev, nxt), np.where(nxt < T, nxt, prev)
    gap = np.maximum(right - left, 1)
    base = on[left] + (on[right] - on[left]) * np.clip(idx - left, 0, None) / gap
    h = max(int(half_window), 1)
    fade = lambda k: 0.5 * (1.0 + np.cos(np.pi * np.clip(k / h, 0.0, 1.0)))  # noqa: E731
    taper = np.maximum(np.where(prev >= 0, fade(idx - prev), 0.0), np.where(nxt < T, fade(nxt - idx), 0.0))
    return np.maximum(np.where(sup, on, base * taper), -low_after)


def floor_guard(robot, motion: Motion) -> Motion:
    """Raise the root in frames whose lowest collision point is below z = 0 (m), by that depth."""
    low = _heights(robot, motion)[1].lowest
    if np.all(low >= 0):
        return motion
    root = motion.root_pos.copy()
    root[:, 2] -= np.minimum(low, 0.0)
    return replace(motion, root_pos=root)


__all__ = ["SmoothParams", "Smoothed", "ROOT_QUAT_MODES", "adaptive_window", "split_points", "contact_cuts", "smooth",
           "smooth_clip", "contact_offset", "floor_guard"]
