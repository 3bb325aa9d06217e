import numpy as np
import pytest

from conftest import shared_motion
from kfa.errors import MotionFileError
from kfa.motion import detect_format, forward_kinematics, load_motion, save_motion
from kfa.motion.convention import wxyz_to_xyzw
from kfa.motion.motion import Motion


def test_default_motion_is_regenerated_identically(robot, default_motion):
    from kfa.motion.default_motion import generate

    fresh = generate(robot)
    np.testing.assert_allclose(fresh.qpos(), default_motion.qpos(), atol=1e-12)
    assert default_motion.num_frames > 200 and default_motion.fps == 50.0


def test_default_motion_keeps_the_left_foot_planted_on_the_floor(robot, default_motion):
    from kfa.motion import lowest_point

    fk = forward_kinematics(robot, default_motion)
    foot = robot.body_id("left_ankle_roll_link")
    assert np.abs(fk.pos[:, foot] - fk.pos[0, foot]).max() < 1e-9
    low = lowest_point(robot, default_motion)
    assert np.abs(low).max() < 1e-3
    right = fk.pos[:, robot.body_id("right_ankle_roll_link"), 2]
    assert right.max() - right.min() > 0.15  # the right leg is lifted during the single-leg balance


@pytest.mark.parametrize("fmt,suffix", [("gmr_qpos", ".npz"), ("beyondmimic", ".npz"), ("lafan_csv", ".csv")])
def test_round_trip_through_every_format(tmp_path, robot, default_motion, fmt, suffix):
    path = tmp_path / f"clip{suffix}"
    src = default_motion if fmt != "lafan_csv" else default_motion.resample(30.0)
    save_motion(src, path, fmt, robot)
    assert detect_format(path) == fmt
    back = load_motion(path, robot)
    assert back.num_frames == src.num_frames and back.fps == src.fps
    np.testing.assert_allclose(back.qpos(), src.qpos(), atol=1e-6)


def test_joints_are_mapped_by_name(tmp_path, robot, default_motion):
    perm = np.random.default_rng(0).permutation(29)
    names = [default_motion.joint_names[i] for i in perm]
    np.savez(tmp_path / "shuffled.npz", fps=50, qpos=np.concatenate(
        [default_motion.root_pos, default_motion.root_quat, default_motion.joint_pos[:, perm]], axis=1),
        joint_names=np.array(names))
    back = load_motion(tmp_path / "shuffled.npz", robot)
    np.testing.assert_allclose(back.joint_pos, default_motion.joint_pos)


def test_resample_preserves_duration_and_interpolates(default_motion):
    m = default_motion.resample(30.0)
    assert abs(m.duration - default_motion.duration) < 1 / 30
    np.testing.assert_allclose(m.joint_pos[3], default_motion.joint_pos[5], atol=1e-12)  # t = 0.1 s
    np.testing.assert_allclose(np.linalg.norm(m.root_quat, axis=1), 1.0)


def test_xyzw_root_quaternion_is_detected_by_forward_kinematics(tmp_path, robot):
    path = shared_motion("holosoma_crawl_slope.npz")
    data = dict(np.load(path))
    data["joint_pos"] = data["joint_pos"].copy()
    data["joint_pos"][:, 3:7] = wxyz_to_xyzw(data["joint_pos"][:, 3:7])
    np.savez(tmp_path / "xyzw.npz", **data)
    good = load_motion(path, robot)
    swapped = load_motion(tmp_path / "xyzw.npz", robot)
    assert swapped.meta.get("root_quat_order_in_file") == "xyzw"
    np.testing.assert_allclose(swapped.root_quat, good.root_quat, atol=1e-12)


def test_real_kungfuathlete_clip(robot):
    m = load_motion(shared_motion("kfa969_single_leg_stance_qpos.npz"), robot)
    assert (m.num_frames, m.fps) == (784, 50.0)
    assert abs(m.root_pos[0, 2] - 0.76) < 1e-3  # starts in the default pose padding


def test_real_holosoma_clip_matches_its_stored_bodies(robot):
    path = shared_motion("holosoma_crawl_slope.npz")
    m = load_motion(path, robot)
    assert (m.num_frames, m.fps) == (959, 50.0)
    assert m.root_pos[:, 2].min() < 0.4  # crawling
    d = np.load(path)
    names = [str(n) for n in d["body_names"]]
    fk = forward_kinematics(robot, m)
    for b in ("left_ankle_roll_link", "right_wrist_yaw_link"):
        err = np.abs(fk.pos[:, robot.body_id(b)] - d["body_pos_w"][:, names.index(b)]).max()
        assert err < 0.01, (b, err)


# -- bad input -----------------------------------------------------------------------------------
def _write(path, content):
    path.write_bytes(content) if isinstance(content, bytes) else path.write_text(content)
    return path


def _qpos_file(tmp_path, name="m.npz", **overrides):
    T = 10
    q = np.zeros((T, 36))
    q[:, 2] = 0.76
    q[:, 3] = 1.0
    data = {"fps": np.array(50), "qpos": q, **overrides}
    np.savez(tmp_path / name, **data)
    return tmp_path / name


@pytest.mark.parametrize("make,expected", [
    (lambda p: p / "missing.npz", "no such motion file"),
    (lambda p: _write(p / "bad.npz", b"PK\x03\x04 truncated"), "not a readable .npz"),
    (lambda p: _qpos_file(p, qpos=np.zeros((10, 30))), "expected 7 + 29"),
    (lambda p: _qpos_file(p, fps=np.array(0.0)), "fps must be > 0"),
    (lambda p: _qpos_file(p, fps=np.array(-5.0)), "fps must be > 0"),
    (lambda p: _qpos_file(p, qpos=np.full((10, 36), np.nan)), "NaN"),
    (lambda p: _qpos_file(p, joint_names=np.array([f"j{i}" for i in range(29)])), "missing joints"),
    (lambda p: _write(p / "x.bvh", "HIERARCHY"), "unknown motion file type"),
    (lambda p: np.savez(p / "k.npz", fps=50) or p / "k.npz", "match no known layout"),
])
def test_bad_motion_files_give_one_line_errors(tmp_path, robot, make, expected):
    path = make(tmp_path)
    with pytest.raises(MotionFileError) as err:
        load_motion(path, robot)
    msg = str(err.value)
    assert expected in msg and str(path) in msg and "\n" not in msg


def test_non_unit_quaternion_is_rejected(robot):
    q = np.tile([2.0, 0, 0, 0], (5, 1))
    with pytest.raises(MotionFileError, match="unit length"):
        Motion(50.0, np.zeros((5, 3)), q, np.zeros((5, 29)), list(robot.joint_names), source="m.npz")
