import numpy as np

from conftest import exact_reset
from kfa.geometry import axis_angle_to_quat, quat_mul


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
    s = env.state
    q = quat_mul(s.body_quat_w[0, s.root], np.array([1.0, 0, 0, 0]))
    assert np.isfinite(q).all()
