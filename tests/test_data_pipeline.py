"""``process`` per clip: forward kinematics once per pose sequence, and the limits met on the
frames actually written, also by a format that writes its own rate (LAFAN CSV, 30 fps)."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from kfa.data.__main__ import main
from kfa.motion.ground import ground_heights
from kfa.data.pipeline import ProcessOptions, process_clip
from kfa.data.smoothing import SmoothParams
from kfa.data.synthetic import corrupt, sway_clip
from kfa.geometry import quat_apply, quat_mul
from kfa.motion import kinematics
from kfa.motion.io import load_motion, save_motion

SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "motions"
REAL = sorted(SHARED.glob("*.npz")) if SHARED.is_dir() else []
PUNCHES = SHARED / "kfa0203_punches_qpos.npz"  # 36 s, the baked reference of the authors' 0203 policy
SUPPORT, PEN = 0.005, 0.001  # m: the limits of docs/data.md


@pytest.fixture(scope="module")
def sway(robot):
    """The fast sway, drifted and jittered like a capture."""
    return corrupt(sway_clip(robot).motion, drift=0.05, jitter=0.004, seed=0, joint_jitter=0.01)


def count_calls(monkeypatch, owner, name: str) -> list[int]:
    """Count the calls of the real ``owner.name`` (the result is not touched)."""
    calls = [0]
    real = getattr(owner, name)

    def counted(*args, **kwargs):
        calls[0] += 1
        return real(*args, **kwargs)

    monkeypatch.setattr(owner, name, counted)
    return calls


def written_quality(robot, path: Path, support: np.ndarray | None = None) -> tuple[float, float]:
    """(support error, penetration) in m of the clip written at ``path``, measured on its own frames."""
    low = ground_heights(robot, load_motion(path, robot)).lowest
    sup = np.ones(low.size, bool) if support is None else support
    return float(np.abs(low[sup]).max()), float(max(0.0, -low.min()))


@pytest.mark.parametrize("preset", ["kfa", "paper"])
def test_process_runs_forward_kinematics_once_per_pose_sequence(monkeypatch, tmp_path, robot, sway, preset):
    src = tmp_path / "clip.npz"
    save_motion(sway, src, "gmr_qpos")  # GMR qpos: loading it runs no kinematics
    frames = count_calls(monkeypatch, kinematics.mujoco, "mj_kinematics")
    velocities = count_calls(monkeypatch, kinematics, "angular_velocity_from_quats")
    opts = ProcessOptions()
    if preset == "paper":
        opts = ProcessOptions(smooth=SmoothParams.preset("paper"))
    process_clip(src, tmp_path / "out.npz", opts)
    # one pass over the input's poses (Algorithm 1, support frames) and one over the smoothed
    # poses (contacts, the written body states); before: 6 passes, velocities each time
    assert frames[0] == 2 * sway.num_frames
    assert velocities[0] == 1  # body velocities of the written BeyondMimic clip, once


def test_body_states_of_the_written_clip_match_a_fresh_forward_kinematics(tmp_path, robot, sway):
    src = tmp_path / "clip.npz"
    save_motion(sway, src, "gmr_qpos")
    process_clip(src, tmp_path / "out.npz", ProcessOptions())
    a = np.load(tmp_path / "out.npz")
    out = load_motion(tmp_path / "out.npz", robot)
    fk = kinematics.forward_kinematics(robot, out)
    np.testing.assert_allclose(a["body_pos_w"], fk.pos[:, 1:], atol=1e-9)
    np.testing.assert_allclose(a["body_lin_vel_w"], fk.lin_vel[:, 1:], atol=1e-6)
    np.testing.assert_allclose(a["body_ang_vel_w"], fk.ang_vel[:, 1:], atol=1e-6)


def test_reuse_poses_only_for_the_same_poses(robot, default_motion):
    poses = kinematics.body_poses(robot, default_motion)
    lent = kinematics.BodyPoses(poses.pos + 1.0, poses.quat)  # recognisable
    other = default_motion.resample(25.0)
    with kinematics.reuse_poses(robot, default_motion, lent):
        assert kinematics.body_poses(robot, default_motion) is lent
        assert kinematics.forward_kinematics(robot, default_motion).pos is lent.pos
        np.testing.assert_allclose(kinematics.body_poses(robot, other).pos[0], poses.pos[0], atol=1e-12)
    np.testing.assert_allclose(kinematics.body_poses(robot, default_motion).pos, poses.pos, atol=1e-12)


def test_geom_lowest_equals_the_full_rotation(robot, default_motion):
    p = kinematics.body_poses(robot, default_motion)
    g = robot.collision_geoms
    m = robot.model
    b = m.geom_bodyid[g]
    centre = p.pos[:, b, 2] + quat_apply(p.quat[:, b], m.geom_pos[g])[..., 2]
    axis = quat_apply(quat_mul(p.quat[:, b], m.geom_quat[g]), np.array([0.0, 0.0, 1.0]))[..., 2]
    capsule = m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE
    assert np.all(capsule | (m.geom_type[g] == mujoco.mjtGeom.mjGEOM_SPHERE))
    expected = centre - m.geom_size[g, 0] - np.where(capsule, np.abs(axis) * m.geom_size[g, 1], 0.0)
    np.testing.assert_allclose(kinematics.geom_lowest(robot, p.pos, p.quat, g), expected, atol=1e-12)


def test_interpolating_between_frames_on_the_floor_dips_below_it(robot):
    """Why the written rate matters: every frame of the truth is on the floor, yet its 30 fps
    resampling (what the LAFAN CSV writer does) is 2.5 mm below it."""
    truth = sway_clip(robot).motion
    assert np.abs(ground_heights(robot, truth).lowest).max() < 1e-9
    assert ground_heights(robot, truth.resample(30.0)).lowest.min() < -0.002


@pytest.mark.parametrize("fmt", ["beyondmimic", "lafan_csv"])
def test_process_meets_the_limits_on_the_written_frames(capsys, tmp_path, robot, sway, fmt):
    raw = tmp_path / "raw"
    raw.mkdir()
    save_motion(sway, raw / "sway.npz", "gmr_qpos")
    assert main(["process", str(raw), str(tmp_path / "out"), "--quiet", "--to", fmt]) == 0
    out = tmp_path / "out" / ("sway.csv" if fmt == "lafan_csv" else "sway.npz")
    written = load_motion(out, robot)
    assert written.fps == (30.0 if fmt == "lafan_csv" else 50.0)
    support, pen = written_quality(robot, out)  # every frame of the sway is a support frame
    assert support <= SUPPORT and pen <= PEN
    assert f"penetration {1e3 * pen:.1f} mm" in capsys.readouterr().out  # the quality line is the written clip's


def test_fix_height_and_smooth_to_csv_meet_the_limits(capsys, tmp_path, robot, sway):
    src = tmp_path / "sway.npz"
    save_motion(sway, src, "gmr_qpos")
    assert main(["fix-height", str(src), str(tmp_path / "fixed.npz")]) == 0
    assert main(["smooth", str(tmp_path / "fixed.npz"), str(tmp_path / "smooth.csv")]) == 0
    assert written_quality(robot, tmp_path / "smooth.csv")[1] <= PEN


def test_convert_warns_when_resampling_dips_below_the_floor(capsys, tmp_path, robot):
    src = tmp_path / "truth.npz"
    save_motion(sway_clip(robot).motion, src, "gmr_qpos")
    assert main(["convert", str(src), str(tmp_path / "t.csv"), "--to", "lafan_csv"]) == 0
    err = capsys.readouterr().err
    assert "warning:" in err and "resampling from 50 to 30 fps puts the robot 2.5 mm below the floor" in err
    assert main(["convert", str(src), str(tmp_path / "t.npz"), "--to", "gmr"]) == 0
    assert "warning" not in capsys.readouterr().err  # same frames: nothing interpolated


@pytest.mark.skipif(not REAL, reason="../shared/motions is absent")
@pytest.mark.parametrize("path", REAL, ids=lambda p: p.name)
@pytest.mark.parametrize("fmt", ["beyondmimic", "lafan_csv"])
def test_real_clips_meet_the_limits_as_written(tmp_path, robot, path, fmt):
    out = tmp_path / ("out.csv" if fmt == "lafan_csv" else "out.npz")
    quality = process_clip(path, out, ProcessOptions(fmt=fmt))
    assert quality.problems() == []
    support, pen = written_quality(robot, out)  # the real clips here never leave the floor
    assert support <= SUPPORT and pen <= PEN


@pytest.mark.skipif(not PUNCHES.is_file(), reason="../shared/motions/kfa0203_punches_qpos.npz is absent")
def test_36_s_punches_meet_the_penetration_limit_at_30_fps(tmp_path, robot):
    """Before: 3.7 mm at 30 fps (frame 251, t = 8.37 s, between 50 fps frames 418 and 419: the
    right foot planted while the right hip rolls and pitches at ≈ 10 rad/s)."""
    assert load_motion(PUNCHES, robot).num_frames == 1802
    process_clip(PUNCHES, tmp_path / "out.csv", ProcessOptions(fmt="lafan_csv"))
    assert written_quality(robot, tmp_path / "out.csv")[1] <= PEN
