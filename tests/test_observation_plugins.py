import numpy as np

from conftest import exact_reset
from kfa.geometry import axis_angle_to_quat


def test_policy_and_critic_groups_have_beyondmimic_sizes(make_env):
    env = make_env(num_envs=2)
    obs = env.reset()
    B = len(env.robot.cfg.tracked_bodies)
    assert obs["policy"].shape == (2, 58 + 3 + 6 + 3 + 3 + 29 + 29 + 29)
    assert obs["critic"].shape == (2, 58 + 3 + 6 + 3 * B + 6 * B + 3 + 3 + 29 + 29 + 29)
    assert obs["policy"].dtype == np.float32


def test_anchor_terms_are_zero_and_identity_on_the_reference(make_env):
    env = make_env(num_envs=2, training=False)
    s = exact_reset(env, 10)
    from kfa.plugins.observation.motion_anchor_ori_b import motion_anchor_ori_b
    from kfa.plugins.observation.motion_anchor_pos_b import motion_anchor_pos_b

    np.testing.assert_allclose(motion_anchor_pos_b(s, None), 0.0, atol=1e-9)
    np.testing.assert_allclose(motion_anchor_ori_b(s, None), np.tile([1, 0, 0, 1, 0, 0], (2, 1)), atol=1e-9)


def test_anchor_position_is_expressed_in_the_robot_anchor_frame(make_env):
    env = make_env(num_envs=1, training=False)
    s = exact_reset(env, 10)
    from kfa.plugins.observation.motion_anchor_pos_b import motion_anchor_pos_b

    a = s.anchor
    s.body_quat_w = s.body_quat_w.copy()
    s.body_quat_w[0, a] = axis_angle_to_quat(np.array([0, 0, np.pi / 2]))  # robot anchor faces +y
    s.body_pos_w = s.body_pos_w.copy()
    s.ref_body_pos_w = s.ref_body_pos_w.copy()
    s.ref_body_pos_w[0, a] = s.body_pos_w[0, a] + [0.0, 1.0, 0.0]  # reference 1 m along world +y
    np.testing.assert_allclose(motion_anchor_pos_b(s, None)[0], [1.0, 0.0, 0.0], atol=1e-9)


def test_noise_only_in_training(make_env):
    train = make_env(num_envs=2, training=True, seed=1)
    ev = make_env(num_envs=2, training=False, seed=1)
    for env in (train, ev):
        exact_reset(env, 20)
    diff = np.abs(train.obs["policy"] - ev.obs["policy"])
    assert diff.max() > 1e-3  # noise present in the training env
    np.testing.assert_allclose(train.obs["critic"], ev.obs["critic"], atol=1e-6)  # critic is noiseless
    ref = make_env(num_envs=2, training=False, seed=1)
    exact_reset(ref, 20)
    np.testing.assert_array_equal(ref.obs["policy"], ev.obs["policy"])


def test_last_action_and_joint_terms(make_env):
    env = make_env(num_envs=1, training=False)
    exact_reset(env, 0)
    a = np.full((1, 29), 0.1)
    env.advance(a)
    obs = env.observe()["policy"][0]
    np.testing.assert_allclose(obs[-29:], 0.1, atol=1e-6)
    np.testing.assert_allclose(obs[:29], env.state.ref_joint_pos[0], atol=1e-6)  # command starts the group


def test_body_frame_terms_on_a_rotated_moving_robot(make_env):
    from kfa.plugins.observation.base_ang_vel import base_ang_vel
    from kfa.plugins.observation.base_lin_vel import base_lin_vel
    from kfa.plugins.observation.body_ori_b import body_ori_b
    from kfa.plugins.observation.body_pos_b import body_pos_b
    from kfa.plugins.observation.joint_pos_rel import joint_pos_rel

    env = make_env(num_envs=1, training=False)
    s = exact_reset(env, 0)
    yaw90 = axis_angle_to_quat(np.array([0.0, 0.0, np.pi / 2]))
    B = len(s.body_names)
    s.body_quat_w = np.tile(yaw90, (1, B, 1))
    s.body_pos_w = np.zeros((1, B, 3))
    s.body_pos_w[0, :, 1] = np.arange(B)  # body b at y = b (world)
    s.body_lin_vel_w = np.tile([0.0, 2.0, 0.0], (1, B, 1))  # moving along world +y
    s.body_ang_vel_w = np.tile([0.0, 0.0, 1.5], (1, B, 1))
    np.testing.assert_allclose(base_lin_vel(s, None)[0], [2.0, 0.0, 0.0], atol=1e-12)  # forward in the body frame
    np.testing.assert_allclose(base_ang_vel(s, None)[0], [0.0, 0.0, 1.5], atol=1e-12)
    pos = body_pos_b(s, None).reshape(B, 3)
    np.testing.assert_allclose(pos[:, 0], np.arange(B) - s.anchor, atol=1e-12)  # world +y = anchor-frame +x
    np.testing.assert_allclose(body_ori_b(s, None).reshape(B, 6), np.tile([1, 0, 0, 1, 0, 0], (B, 1)), atol=1e-12)
    s.joint_pos = s.default_joint_pos[None, :] + 0.25
    np.testing.assert_allclose(joint_pos_rel(s, None), 0.25)
