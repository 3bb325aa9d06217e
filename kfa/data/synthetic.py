"""Synthetic clips with known truth, built by forward kinematics on kfa's model (tests, benchmark).

Every truth clip stands on the floor z = 0 (lowest collision point at 0 in contact frames); a jump
clip's flight is ballistic (g = 9.81 m/s²). ``corrupt`` adds the artefacts of video capture: a slow
root height drift and per-frame jitter.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from kfa.geometry import quat_apply, quat_mul, slerp
from kfa.motion.kinematics import lowest_point
from kfa.motion.motion import Motion

FPS = 50.0
_CROUCH = {"hip_pitch": -0.55, "knee": 1.1, "ankle_pitch": -0.55}  # added per unit of crouch


@dataclass
class TruthClip:
    """motion: the truth (on the floor); airborne: (T,) bool, frames in flight."""

    motion: Motion
    airborne: np.ndarray


def _joints(robot, crouch: np.ndarray) -> np.ndarray:
    q = np.tile(robot.default_joint_pos, (crouch.size, 1))
    for side in ("left", "right"):
        for j, v in _CROUCH.items():
            q[:, robot.joint_names.index(f"{side}_{j}_joint")] += v * crouch
    return q


def _grounded(robot, joints: np.ndarray, fps: float, source: str) -> Motion:
    T = joints.shape[0]
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (T, 1))
    m = Motion(fps, np.zeros((T, 3)), quat, joints, list(robot.joint_names), source=source)
    m.root_pos[:, 2] = -lowest_point(robot, m)
    return m


def _ease(t: np.ndarray, keys: list[tuple[float, float]]) -> np.ndarray:
    """Piecewise cosine-eased curve through (time s, value) keys."""
    times = np.array([k[0] for k in keys])
    vals = np.array([k[1] for k in keys])
    seg = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(keys) - 2)
    a = np.clip((t - times[seg]) / (times[seg + 1] - times[seg]), 0.0, 1.0)
    return vals[seg] + (vals[seg + 1] - vals[seg]) * (0.5 - 0.5 * np.cos(np.pi * a))


def squat_clip(robot, depth: float = 0.20, fps: float = FPS, duration: float = 6.0) -> TruthClip:
    """Stand, squat twice (root down by ``depth`` m), stand; feet always flat on the floor."""
    t = np.arange(int(round(duration * fps)) + 1) / fps
    stand = _grounded(robot, _joints(robot, np.zeros(2)), fps, "").root_pos[0, 2]
    lo, hi = 0.0, 2.0
    for _ in range(30):  # bisection for the crouch amount giving ``depth``
        mid = 0.5 * (lo + hi)
        z = _grounded(robot, _joints(robot, np.full(2, mid)), fps, "").root_pos[0, 2]
        lo, hi = (mid, hi) if stand - z < depth else (lo, mid)
    c = 0.5 * (lo + hi)
    crouch = _ease(t, [(0, 0), (1.0, 0), (2.0, c), (2.5, c), (3.3, 0), (3.6, 0), (4.5, c), (5.0, 0), (duration, 0)])
    return TruthClip(_grounded(robot, _joints(robot, crouch), fps, "synthetic squat"), np.zeros(t.size, bool))


def jump_clip(robot, flight: float = 0.4, fps: float = FPS, duration: float = 6.0) -> TruthClip:
    """Stand, crouch, push off, ballistic flight of ``flight`` s, land, absorb, stand."""
    t = np.arange(int(round(duration * fps)) + 1) / fps
    t_off = 2.7
    t_land = t_off + flight
    crouch = _ease(t, [(0, 0), (2.0, 0), (2.45, 0.9), (t_off, 0.0), (t_land, 0.0), (t_land + 0.25, 0.7),
                       (t_land + 0.9, 0.0), (duration, 0.0)])
    m = _grounded(robot, _joints(robot, crouch), fps, "synthetic jump")
    i_off, i_land = int(round(t_off * fps)), int(round(t_land * fps))
    z0 = m.root_pos[i_off, 2]  # same pose at take-off and landing: land at the take-off height
    v0 = 0.5 * 9.81 * flight
    tau = t[i_off:i_land + 1] - t[i_off]
    m.root_pos[i_off:i_land + 1, 2] = z0 + v0 * tau - 0.5 * 9.81 * tau ** 2
    air = np.zeros(t.size, bool)
    air[i_off + 1:i_land] = True
    return TruthClip(m, air)


def fast_clip(robot, duration: float = 40.0, fps: float = FPS, seed: int = 0) -> TruthClip:
    """``duration`` s of fast punching in a stance whose depth keeps changing: punches of 0.25 to
    0.5 s, the crouch varying at 0.4 to 1 Hz, waist twists, and the feet lifted in turn (knee
    raises of 0.5 to 0.8 s, one foot always down). Some foot is on the floor in every frame (every
    frame a support frame), so the truth clearance is 0 throughout."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(round(duration * fps)) + 1) / fps
    crouch = 0.45 + 0.25 * np.sin(2 * np.pi * rng.uniform(0.4, 1.0) * t + rng.uniform(0, np.pi))
    q = _joints(robot, crouch)
    names = robot.joint_names
    for k, side in enumerate(("left", "right")):
        period = rng.uniform(0.25, 0.5)
        phase = (t / period + 0.5 * k) % 2.0  # out: 0..1, back: 1..2
        reach = 0.5 - 0.5 * np.cos(np.pi * np.minimum(phase, 2.0 - phase))
        q[:, names.index(f"{side}_shoulder_pitch_joint")] += -0.3 - 1.15 * reach
        q[:, names.index(f"{side}_elbow_joint")] += 1.5 - 1.45 * reach
    q[:, names.index("waist_yaw_joint")] += 0.4 * np.sin(2 * np.pi * 0.7 * t)
    step = rng.uniform(0.5, 0.8)
    lift = np.sin(np.pi * t / step)  # > 0: left foot up, < 0: right foot up
    for side, amount in (("left", np.maximum(lift, 0.0)), ("right", np.maximum(-lift, 0.0))):
        q[:, names.index(f"{side}_hip_pitch_joint")] += -0.9 * amount
        q[:, names.index(f"{side}_knee_joint")] += 1.2 * amount
    return TruthClip(_grounded(robot, q, fps, "synthetic fast punches"), np.zeros(t.size, bool))


def sway_clip(robot, hz: float = 4.0, amplitude: float = 0.6, fps: float = FPS, duration: float = 4.0) -> TruthClip:
    """Fast side-to-side sway in a half crouch over both planted feet: hip and ankle rolls
    counter-rotate by ``amplitude`` rad at ``hz`` Hz, so the feet stay flat on the floor. Joint
    rates reach 2π·hz·amplitude rad/s (15 rad/s by default; a real 36 s punching clip reaches
    10 rad/s at the support hip): poses interpolated linearly between two frames on the floor put
    the feet 2.5 mm below it at 30 fps (the legs swing on arcs, the interpolation takes chords)."""
    t = np.arange(int(round(duration * fps)) + 1) / fps
    q = _joints(robot, np.full(t.size, 0.4))
    roll = amplitude * np.sin(2 * np.pi * hz * t)
    for side in ("left", "right"):
        q[:, robot.joint_names.index(f"{side}_hip_roll_joint")] += roll
        q[:, robot.joint_names.index(f"{side}_ankle_roll_joint")] -= roll
    return TruthClip(_grounded(robot, q, fps, "synthetic fast sway"), np.zeros(t.size, bool))


def corrupt(motion: Motion, drift: float = 0.12, jitter: float = 0.004, seed: int = 0,
            waves: float = 0.5, joint_jitter: float = 0.0) -> Motion:
    """Root height + a slow drift (peak to peak ``drift`` m: a ramp plus ``waves`` sine periods over
    the clip) + Gaussian per-frame jitter (σ = ``jitter`` m); joints + Gaussian per-frame jitter
    (σ = ``joint_jitter`` rad)."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, motion.num_frames)
    shape = 0.6 * s + 0.4 * np.sin(2 * np.pi * waves * s + rng.uniform(0, np.pi))
    d = drift * (shape - shape.min()) / max(np.ptp(shape), 1e-12)
    root = motion.root_pos.copy()
    root[:, 2] += d + rng.normal(0.0, jitter, motion.num_frames)
    joints = motion.joint_pos + (rng.normal(0.0, joint_jitter, motion.joint_pos.shape) if joint_jitter else 0.0)
    return replace(motion, root_pos=root, joint_pos=joints, source=f"{motion.source} (corrupted)")


def variation(base: Motion, frames: int, seed: int) -> Motion:
    """A ``frames``-long window of ``base`` (joints in the robot's order) at a random offset and
    speed, with small joint offsets and a random heading; still on the floor only approximately."""
    rng = np.random.default_rng(seed)
    speed = rng.uniform(0.85, 1.15)
    src = np.clip((np.arange(frames) * speed + rng.uniform(0, max(base.num_frames - frames * speed, 1))),
                  0, base.num_frames - 1)
    i0 = np.floor(src).astype(int)
    i1 = np.minimum(i0 + 1, base.num_frames - 1)
    a = (src - i0)[:, None]
    lerp = lambda x: x[i0] + (x[i1] - x[i0]) * a  # noqa: E731
    yaw = rng.uniform(-np.pi, np.pi)
    qz = np.array([np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2)])
    quat = quat_mul(qz, slerp(base.root_quat[i0], base.root_quat[i1], a[:, 0]))
    pos = quat_apply(qz, lerp(base.root_pos))
    joints = lerp(base.joint_pos) + rng.normal(0.0, 0.02, base.joint_pos.shape[1])
    return replace(base, root_pos=pos, root_quat=quat, joint_pos=joints, source=f"variation {seed}")


__all__ = ["FPS", "TruthClip", "squat_clip", "jump_clip", "fast_clip", "sway_clip", "corrupt", "variation"]
