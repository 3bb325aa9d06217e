import json

import numpy as np
import pytest

from kfa.evaluation.config import EvalConfig
from kfa.evaluation.protocol import evaluate, format_table
from kfa.motion.motion import Motion


def _standing_clip(robot, frames):
    q = np.tile(robot.default_qpos(), (frames, 1))
    return Motion(50.0, q[:, :3], q[:, 3:7], q[:, robot.qpos_adr], list(robot.joint_names), source="standing")


def _factory(make_env, motion):
    return lambda n, s: make_env(["init_state.scale=%s" % s], num_envs=n, motion=motion, training=False)


def replay(env):
    return (env.state.ref_joint_pos - env.robot.default_joint_pos) / env.action_scale


def test_short_standing_clip_succeeds(make_env, robot):
    m = evaluate(_factory(make_env, _standing_clip(robot, 15)), replay, EvalConfig(num_trials=3), progress=False)
    assert m["successes"] == 3 and m["success"] == 1.0
    # PD on a constant target sags under gravity (kp = 40 N·m/rad at the hips): errors stay small
    assert all(t["e_mpboe"] < 15.0 for t in m["trials"])
    assert m["smoothness"] < 1e-9  # replaying a constant pose: the action never changes
    assert json.dumps({k: v for k, v in m.items() if not k.startswith("_")})


def test_default_motion_replay_fails_and_errors_stop_at_the_failure(make_env, default_motion):
    cfg = EvalConfig(num_trials=2)
    m = evaluate(_factory(make_env, default_motion), replay, cfg, progress=False)
    assert m["successes"] == 0
    for t in m["trials"]:
        assert t["failed_at_frame"] is not None and t["tracked_s"] < 5.0
    assert m["_pos_err_trace"].shape[0] <= max(t["failed_at_frame"] for t in m["trials"]) + 1
    table = format_table([("replay", m)], budget="test")
    assert "0/2" in table and "not the paper" in table


def test_evaluation_is_deterministic(make_env, default_motion):
    cfg = EvalConfig(num_trials=3, max_frames=40)
    a = evaluate(_factory(make_env, default_motion), replay, cfg, seed=0, progress=False)
    b = evaluate(_factory(make_env, default_motion), replay, cfg, seed=0, progress=False)
    assert a["trials"] == b["trials"]
    assert a["trials"][1]["e_mpboe"] != a["trials"][0]["e_mpboe"]  # trials differ by initial noise


def test_continue_after_failure_counts_bad_frames(make_env, default_motion):
    cfg = EvalConfig(num_trials=1, max_frames=200, continue_after_failure=True)
    m = evaluate(_factory(make_env, default_motion), replay, cfg, progress=False)
    assert m["trials"][0]["bad_frames"] > 0 and m["_pos_err_trace"].shape[0] == 200


def test_recovery_time_is_measured_after_the_first_failure(make_env, robot):
    """Real physics: both elbows are driven 1.2 rad off the reference for 0.18 s, then released;
    the wrists leave the 0.1 m tolerance, come back, and the trial counts as recovered."""
    elbows = robot.joint_index([".*_elbow_joint"])

    def swing_then_replay(env):
        a = replay(env)
        if 3 <= env.state.time_idx[0] < 12:
            a[:, elbows] += 1.2
        return a

    cfg = EvalConfig(num_trials=1, body_pos_threshold=0.1, continue_after_failure=True, video=False, plot=False)
    m = evaluate(_factory(make_env, _standing_clip(robot, 60)), swing_then_replay, cfg, progress=False)
    err = m["_pos_err_trace"][:, 0]
    bad = err > 0.1
    first = int(np.argmax(bad))
    back = first + int(np.argmax(~bad[first:]))
    t = m["trials"][0]
    assert 3 <= first < 12 and back > first
    assert t["failed_at_frame"] == first + 1 and not t["success"]  # trace index k holds frame k + 1
    assert t["recovery_s"] == pytest.approx((back - first) * 0.02)
    assert t["bad_frames"] == int(bad.sum()) and m["recovered"] == 1


def test_e_mpboe_term_is_the_mean_angle_over_non_root_bodies(make_env):
    from conftest import exact_reset
    from kfa.evaluation.meter import _root_relative_angle
    from kfa.geometry import axis_angle_to_quat, quat_mul

    s = exact_reset(make_env(num_envs=1, training=False), 30)
    np.testing.assert_allclose(_root_relative_angle(s), 0.0, atol=1e-7)
    hand = s.body_index(["left_wrist_yaw_link"])[0]
    s.body_quat_w = s.body_quat_w.copy()
    s.body_quat_w[0, hand] = quat_mul(axis_angle_to_quat(np.array([0.0, 0.3, 0.0])), s.body_quat_w[0, hand])
    ang = _root_relative_angle(s)
    assert ang.shape == (1, len(s.body_names) - 1)
    np.testing.assert_allclose(ang.mean(), 0.3 / (len(s.body_names) - 1), rtol=1e-6)
