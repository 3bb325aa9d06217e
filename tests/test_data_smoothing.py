"""Savitzky–Golay smoothing: window rules, unit quaternions, full turns, piecewise variant, floor guard."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from kfa.motion.ground import ground_heights
from kfa.data.smoothing import SmoothParams, adaptive_window, smooth, split_points
from kfa.geometry import axis_angle_to_quat, quat_angle, quat_mul
from kfa.motion.motion import Motion


@pytest.mark.parametrize("T,order,window,expected", [
    (500, 3, None, 51), (576, 3, None, 59), (100, 3, None, 11), (30, 3, None, 5), (3, 3, None, 3),
    (4, 3, None, 3), (40, 5, None, 7), (500, 3, 24, 25), (500, 3, 1000, 499), (501, 3, 1000, 501),
])
def test_adaptive_window(T, order, window, expected):
    w = adaptive_window(T, order, window)
    assert w == expected
    assert w % 2 == 1 and w <= T


def _spin_motion(T: int, rate: float, noise: float = 0.0, seed: int = 0) -> Motion:
    rng = np.random.default_rng(seed)
    t = np.arange(T) / 50.0
    q = axis_angle_to_quat(np.stack([np.zeros(T), np.zeros(T), rate * t], axis=1))
    if noise:
        q = quat_mul(q, axis_angle_to_quat(rng.normal(0, noise, (T, 3))))
    return Motion(50.0, np.tile([0.0, 0.0, 0.8], (T, 1)), q, np.zeros((T, 2)), ["a", "b"])


def test_root_orientation_stays_unit_and_keeps_full_turns():
    clean = _spin_motion(400, rate=2 * np.pi)  # one turn per second: 8 turns in the clip
    noisy = _spin_motion(400, rate=2 * np.pi, noise=0.05)
    out = smooth(noisy, SmoothParams(window=41))
    np.testing.assert_allclose(np.linalg.norm(out.root_quat, axis=1), 1.0, atol=1e-12)
    err_before = quat_angle(noisy.root_quat, clean.root_quat)
    err_after = quat_angle(out.root_quat, clean.root_quat)
    assert err_after.mean() < 0.3 * err_before.mean()
    # a constant-rate spin is a polynomial path in the tangent space: kept exactly
    np.testing.assert_allclose(quat_angle(smooth(clean).root_quat, clean.root_quat), 0.0, atol=1e-6)


def test_root_quat_none_and_channels_filtered_independently():
    m = _spin_motion(200, rate=1.0, noise=0.05)
    rng = np.random.default_rng(1)
    m = replace(m, joint_pos=rng.normal(0, 0.1, (200, 2)), root_pos=m.root_pos + rng.normal(0, 0.01, (200, 3)))
    out = smooth(m, SmoothParams(window=21, root_quat="none"))
    np.testing.assert_array_equal(out.root_quat, m.root_quat)
    from scipy.signal import savgol_filter

    np.testing.assert_allclose(out.joint_pos[:, 1], savgol_filter(m.joint_pos[:, 1], 21, 3, mode="interp"))
    np.testing.assert_allclose(out.root_pos[:, 0], savgol_filter(m.root_pos[:, 0], 21, 3, mode="interp"))


def test_piecewise_splits_at_kinks():
    z = np.full(250, 0.8)
    z[100:150] = 0.8 + np.linspace(0.0, 0.3, 50)  # a ramp: kinks at 100 and 149
    z[150:] = 1.1
    cuts = split_points(z, 4.0)
    assert set(cuts) <= {99, 100, 101, 149, 150, 151} and len(cuts) >= 2
    T = z.size
    m = Motion(50.0, np.stack([np.zeros(T), np.zeros(T), z], 1), np.tile([1.0, 0, 0, 0], (T, 1)), np.zeros((T, 1)), ["j"])
    out = smooth(m, SmoothParams(piecewise=True))
    np.testing.assert_allclose(out.root_pos[:, 2], z, atol=1e-9)  # linear pieces are kept
    whole = smooth(m, SmoothParams.preset("paper"))
    assert np.abs(whole.root_pos[:, 2] - z).max() > 0.005  # the whole-clip window rounds the kinks


def test_short_clip_and_floor_guard(robot, default_motion):
    short = replace(default_motion, root_pos=default_motion.root_pos[:4], root_quat=default_motion.root_quat[:4],
                    joint_pos=default_motion.joint_pos[:4])
    assert smooth(short).num_frames == 4
    rng = np.random.default_rng(0)
    noisy = replace(default_motion, joint_pos=default_motion.joint_pos + rng.normal(0, 0.03, default_motion.joint_pos.shape))
    for params in (SmoothParams(), SmoothParams(keep_contact=False, floor_guard=True)):
        assert ground_heights(robot, smooth(noisy, params, robot=robot)).lowest.min() >= -1e-9
    unguarded = smooth(noisy, SmoothParams(keep_contact=False), robot=robot)
    assert ground_heights(robot, unguarded).lowest.min() < -1e-4
