"""holosoma's whole-body-tracking motion command, as the KungFuAthlete authors ran it: default-pose
padding of the clip, starts at frame 0, the reference held at frame 0, and the end of the motion
as a termination."""

import numpy as np
import pytest

from conftest import compose, exact_reset
from kfa.geometry import yaw_quat
from kfa.motion.padding import pad_default_pose


def test_padding_runs_from_the_default_pose_to_the_clip_and_back(robot, default_motion):
    m = default_motion.reorder(robot.joint_names)
    padded = pad_default_pose(default_motion, robot, before_s=2.0, after_s=1.0)
    nb, na = int(round(2.0 * m.fps)), int(round(1.0 * m.fps))
    assert padded.num_frames == m.num_frames + nb + na and padded.fps == m.fps
    for k, edge in ((0, 0), (-1, -1)):  # the outer ends: the default pose under the clip's xy and heading
        np.testing.assert_allclose(padded.joint_pos[k], robot.default_joint_pos)
        np.testing.assert_allclose(padded.root_pos[k], [*m.root_pos[edge, :2], robot.cfg.default_root_height])
        assert abs(abs(np.dot(padded.root_quat[k], yaw_quat(m.root_quat[edge]))) - 1) < 1e-12
    np.testing.assert_allclose(padded.joint_pos[nb:nb + m.num_frames], m.joint_pos)  # the clip, unrepeated
    np.testing.assert_allclose(padded.root_quat[nb:nb + m.num_frames], m.root_quat)
    steps = np.abs(np.diff(padded.joint_pos[:nb + 1], axis=0)).max(axis=0)
    np.testing.assert_allclose(steps, np.abs(m.joint_pos[0] - robot.default_joint_pos) / nb, atol=1e-12)  # linear
    assert pad_default_pose(default_motion, robot).num_frames == m.num_frames
    with pytest.raises(ValueError, match=">= 0 s"):
        pad_default_pose(default_motion, robot, before_s=-1.0)


def test_the_padding_config_reaches_the_run(tmp_path):
    from kfa.launch.app import setup
    from kfa.launch.schema import validate_config

    cfg = compose(["compute=smoke", "motion.prepend_default_pose_s=2.0", "motion.append_default_pose_s=2.0"])
    ctx, _ = setup(validate_config(cfg), tmp_path / "run")
    plain, _ = setup(validate_config(compose(["compute=smoke"])), tmp_path / "plain")
    assert ctx.motion.num_frames == plain.motion.num_frames + 2 * int(round(2.0 * plain.motion.fps))
    assert not (tmp_path / "run").exists()  # setup writes nothing


def test_starts_at_frame_zero_with_the_configured_probability(make_env):
    env = make_env(["env.start_at_frame_zero_prob=1.0"], num_envs=16)
    assert (env.state.time_idx == 0).all()
    env = make_env(["env.start_at_frame_zero_prob=0.2"], num_envs=16)
    starts = np.concatenate([env._start_frames(500) for _ in range(4)])
    assert 0.15 < np.mean(starts == 0) < 0.25


def test_the_reference_holds_at_frame_zero_in_training_only(make_env):
    over = ["env.start_at_frame_zero_prob=1.0", "env.freeze_at_frame_zero_prob=0.95", "~termination.terms.bad_tracking"]
    env, evaluation = make_env(over, num_envs=256), make_env(over, num_envs=4, training=False)
    exact_reset(env, 0)
    exact_reset(evaluation, 0)
    still = []
    for _ in range(10):
        env.step(np.zeros((256, 29)))
        evaluation.step(np.zeros((4, 29)))
        still.append(float(np.mean(env.state.time_idx == 0)))
    assert 0.90 < still[0] < 0.99 and 0.5 < still[-1] < 0.7  # 0.95 and 0.95^10 ≈ 0.60
    assert (env.state.time_idx <= 10).all() and (env.state.episode_step == 10).all()  # the time-out clock runs
    assert (evaluation.state.time_idx == 10).all()


def test_terminate_ends_the_episode_at_the_clip_end_as_a_failure(make_env):
    env = make_env(["env.end_of_motion=terminate", "~termination.terms.bad_tracking"], num_envs=1)
    exact_reset(env, env.ref.num_frames - 2)
    res = env.step(np.zeros((1, 29)))
    assert res.terminated[0] and not res.truncated[0]
    assert res.info["log"]["Episode_Termination/motion_end"] == 1.0
    assert res.info["log"]["Episode_Termination/time_out"] == 0.0


def test_the_authors_row_is_kfa_with_their_rewards_terminations_and_motion_command():
    kfa, authors = compose(["+experiment=kfa"]), compose(["+experiment=kfa_authors_969"])
    assert authors.reward == compose(["reward=kfa_authors_969"]).reward
    assert authors.termination == compose(["termination=kfa_authors"]).termination
    assert authors.sampler.name == "beyondmimic_adaptive" and authors.recovery == kfa.recovery
    assert authors.motion.prepend_default_pose_s == authors.motion.append_default_pose_s == 2.0
    changed = {k for k in authors.env if authors.env[k] != kfa.env[k]}
    assert changed == {"start_at_frame_zero_prob", "freeze_at_frame_zero_prob", "end_of_motion"}
    assert (authors.env.start_at_frame_zero_prob, authors.env.freeze_at_frame_zero_prob,
            authors.env.end_of_motion) == (0.2, 0.95, "terminate")
