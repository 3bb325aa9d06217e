"""Contact-preserving smoothing: the limits that fix-height + smooth and process guarantee on
synthetic clips with known truth and on the shared real clips, the offset rule itself, the
default window, and the quality report of info / smooth / process."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from kfa.data.__main__ import main
from kfa.motion.ground import ground_heights
from kfa.data.height import HeightParams, fix_height
from kfa.data.pipeline import ProcessOptions, process_clip
from kfa.data.smoothing import SmoothParams, contact_cuts, contact_offset, smooth
from kfa.data.synthetic import corrupt, fast_clip, jump_clip, squat_clip
from kfa.motion.io import load_motion, save_motion
from kfa.motion.kinematics import forward_kinematics

SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "motions"
REAL = sorted(SHARED.glob("*.npz")) if SHARED.is_dir() else []
SUPPORT, PEN, AIR_RMSE = 0.005, 0.001, 0.02  # m: the limits of docs/data.md


def fix_and_smooth(robot, motion, params=None):
    fixed = fix_height(motion, ground_heights(robot, motion), HeightParams()).motion
    return fixed, smooth(fixed, params or SmoothParams(), robot)


def check_limits(robot, out, support):
    low = ground_heights(robot, out).lowest
    assert np.abs(low[support]).max() <= SUPPORT
    assert low.min() >= -PEN


@pytest.fixture(scope="module")
def fast(robot):
    return fast_clip(robot, duration=40.0)


def test_contact_offset_rule():
    T = 40
    before = np.zeros(T)
    before[10:30] = 0.3  # a 20-frame flight in the input
    after = np.full(T, 0.004)  # the filter lifted everything by 4 mm ...
    after[5] = -0.002  # ... and pushed one support frame under the floor
    after[10:30] = 0.25
    d = contact_offset(before, after, support_tol=0.01, half_window=5)
    sup = before <= 0.01
    np.testing.assert_allclose((after + d)[sup], 0.0, atol=1e-12)  # support frames back on the floor
    np.testing.assert_allclose(d[15:25], 0.0, atol=1e-12)  # the middle of the flight keeps its filtered height
    assert np.all(np.diff(d[9:16]) >= -1e-12) and d[10] < 0  # faded out from the boundary value
    assert np.all(after + d >= -1e-12)
    # nothing on the floor in the input: only the no-penetration guard
    np.testing.assert_allclose(contact_offset(np.ones(4), np.array([0.1, -0.02, 0.0, 0.3]), 0.01, 3), [0, 0.02, 0, 0])


def test_contact_cuts_split_at_flights_not_at_flicker():
    sup = np.ones(30, bool)
    sup[5] = False  # one-frame flicker: not a flight
    sup[12:20] = False
    np.testing.assert_array_equal(contact_cuts(sup), [12, 20])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_long_fast_clip_keeps_every_support_frame_on_the_floor(robot, fast, seed):
    raw = corrupt(fast.motion, drift=0.12, jitter=0.004, seed=seed, joint_jitter=0.01)
    fixed, out = fix_and_smooth(robot, raw)
    every = np.ones(out.num_frames, bool)
    check_limits(robot, out, every)
    # the defect this guards against: the paper's plain T/10 filter lifts such frames by centimetres
    plain = smooth(fixed, SmoothParams.preset("paper"), robot)
    assert ground_heights(robot, plain).lowest.max() > 0.03


def test_contact_keeping_does_not_bring_jitter_back(robot, fast):
    raw = corrupt(fast.motion, drift=0.12, jitter=0.004, seed=0, joint_jitter=0.01)
    fixed, kept = fix_and_smooth(robot, raw)
    plain = smooth(fixed, SmoothParams(keep_contact=False), robot)

    def jitter(m):  # RMS second difference of every body position (m/frame²)
        return np.sqrt(np.mean(np.diff(forward_kinematics(robot, m).pos[:, 1:], 2, axis=0) ** 2))

    assert jitter(kept) <= 1.1 * jitter(plain)
    assert jitter(kept) < 0.6 * jitter(fixed)
    assert jitter(kept) < 1.1 * jitter(fast.motion)  # as smooth as the clean truth


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_jump_flight_stays_ballistic_and_contacts_stay_down(robot, seed):
    jump = jump_clip(robot, flight=0.5)  # apex 0.31 m above the take-off height
    truth = jump.motion.root_pos[:, 2]
    assert truth.max() - truth[0] > 0.3
    raw = corrupt(jump.motion, drift=0.10, jitter=0.004, seed=seed, joint_jitter=0.01)
    _, out = fix_and_smooth(robot, raw)
    air = jump.airborne
    check_limits(robot, out, ~air)
    assert np.sqrt(np.mean((out.root_pos[air, 2] - truth[air]) ** 2)) <= AIR_RMSE
    assert ground_heights(robot, out).lowest[air].max() > 0.2  # the flight is kept


@pytest.mark.parametrize("seed", [0, 1])
def test_squat_is_never_a_jump(robot, seed):
    squat = squat_clip(robot, depth=0.20)
    raw = corrupt(squat.motion, drift=0.10, jitter=0.004, seed=seed, joint_jitter=0.01)
    res = fix_height(raw, ground_heights(robot, raw), HeightParams())
    assert res.jumps.size == 0
    out = smooth(res.motion, SmoothParams(), robot)
    check_limits(robot, out, np.ones(out.num_frames, bool))
    np.testing.assert_allclose(out.root_pos[:, 2], squat.motion.root_pos[:, 2], atol=0.01)


def test_default_window_is_0_2_s_and_paper_preset_is_t_over_10(robot, default_motion):
    assert SmoothParams().frames(576, 50.0) == 11
    assert SmoothParams().frames(300, 30.0) == 7
    assert SmoothParams.preset("paper").frames(576, 50.0) == 59
    assert smooth(default_motion, SmoothParams(), robot).meta["smooth_window"] == 11
    with pytest.raises(ValueError, match="unknown preset"):
        SmoothParams.preset("fast")


@pytest.mark.skipif(not REAL, reason="../shared/motions is absent")
@pytest.mark.parametrize("path", REAL, ids=lambda p: p.name)
def test_process_meets_the_limits_on_real_clips(robot, tmp_path, path):
    quality = process_clip(path, tmp_path / "out.npz", ProcessOptions())
    assert quality.problems() == []
    if "slope" in path.name:  # a real 0.41 m climb: flattened, and said so
        assert len(quality.notes) == 1 and "rises by 0.4" in quality.notes[0]
    else:
        assert quality.notes == []
    out = load_motion(tmp_path / "out.npz", robot)
    motion = load_motion(path, robot)
    fixed = fix_height(motion, ground_heights(robot, motion), HeightParams())
    check_limits(robot, out, fixed.heights.lowest <= 0.01)


def cli(capsys, *args):
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def test_smooth_reports_its_change_notes_the_window_and_warns(capsys, tmp_path, robot, default_motion):
    src = tmp_path / "m.npz"
    save_motion(default_motion, src, "gmr_qpos")
    code, out, err = cli(capsys, "smooth", src, tmp_path / "a.npz")
    assert code == 0 and "window 11 frames (0.22 s)" in out and "max joint change" in out and "warning" not in err
    for asked in (2, 4):
        code, _, err = cli(capsys, "smooth", src, tmp_path / "b.npz", "--window", asked)
        assert code == 0 and f"--window {asked} → 5 frames" in err
    code, out, err = cli(capsys, "smooth", src, tmp_path / "c.npz", "--preset", "paper")
    assert code == 0 and "window 59 frames" in out
    assert "warning:" in err and "by 0.458 rad" in err  # the paper's window bends a 0.4 s punch by 0.46 rad
    code, _, err = cli(capsys, "smooth", src, tmp_path / "d.npz", "--window-s", "-1")
    assert code == 2 and "window_s must be > 0" in err and not (tmp_path / "d.npz").exists()


def test_no_keep_contact_is_the_plain_filter(capsys, tmp_path, robot, fast):
    m = corrupt(fast.motion, drift=0.0, jitter=0.004, seed=0, joint_jitter=0.01)
    src = tmp_path / "m.npz"
    save_motion(m, src, "gmr_qpos")
    assert cli(capsys, "smooth", src, tmp_path / "plain.npz", "--no-keep-contact")[0] == 0
    plain = load_motion(tmp_path / "plain.npz", robot)
    from scipy.signal import savgol_filter

    np.testing.assert_allclose(plain.root_pos[:, 2], savgol_filter(m.root_pos[:, 2], 11, 3, mode="interp"), atol=1e-6)
    assert cli(capsys, "smooth", src, tmp_path / "kept.npz")[0] == 0
    kept = load_motion(tmp_path / "kept.npz", robot)
    assert np.abs(ground_heights(robot, kept).lowest).max() < np.abs(ground_heights(robot, plain).lowest).max()


def test_process_flags_clips_outside_the_limits_and_info_reports_quality(capsys, tmp_path, robot, fast):
    raw = tmp_path / "raw"
    raw.mkdir()
    save_motion(corrupt(fast.motion, 0.12, 0.004, 0, joint_jitter=0.01), raw / "fast.npz", "gmr_qpos")
    short = replace(fast.motion, root_pos=fast.motion.root_pos[:300], root_quat=fast.motion.root_quat[:300],
                    joint_pos=fast.motion.joint_pos[:300])
    save_motion(short, raw / "clean.npz", "gmr_qpos")
    code, out, err = cli(capsys, "process", raw, tmp_path / "kfa", "--quiet")
    assert code == 0 and "2 written (0 flagged)" in out and out.count("support frames within") == 2
    code, out, err = cli(capsys, "process", raw, tmp_path / "paper", "--quiet", "--preset", "paper")
    assert code == 1 and "(2 flagged)" in out
    assert "FLAGGED" in err and "fast.npz: written, but support frames" in err and "limit 5 mm" in err
    assert (tmp_path / "paper" / "fast.npz").is_file()  # written, and said so
    code, out, _ = cli(capsys, "info", raw / "fast.npz")
    assert code == 0 and "support:" in out and "penetration:" in out and "default smoothing would move > 1 cm" in out
    code, out, _ = cli(capsys, "info", tmp_path / "kfa" / "fast.npz", "--json")
    import json

    info = json.loads(out)
    assert info["support_error"] <= SUPPORT and info["penetration"] <= PEN and info["problems"] == []
