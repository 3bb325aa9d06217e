"""Behaviour of every reward plugin, on a real env state that is then perturbed."""

import numpy as np
import pytest

from conftest import exact_reset, reward_term
from kfa.geometry import axis_angle_to_quat, quat_mul

TRACKING = ["motion_global_anchor_position", "motion_global_anchor_orientation", "motion_relative_body_position",
            "motion_relative_body_orientation", "motion_global_body_linear_velocity",
            "motion_global_body_angular_velocity"]


term = reward_term


@pytest.fixture
def state(make_env):
    env = make_env(num_envs=3)
    s = exact_reset(env, 100)
    # sensor velocities are analytic, the reference's are finite differences: align them so that
    # every test below starts from exact tracking
    s.body_lin_vel_w = s.ref_body_lin_vel_w.copy()
    s.body_ang_vel_w = s.ref_body_ang_vel_w.copy()
    return s


def test_reset_on_the_reference_reproduces_reference_velocities(make_env):
    s = exact_reset(make_env(num_envs=1), 100)
    assert np.abs(s.body_lin_vel_w - s.ref_body_lin_vel_w).max() < 0.05
    assert np.abs(s.body_ang_vel_w - s.ref_body_ang_vel_w).max() < 0.2


def test_tracking_rewards_are_one_on_the_reference(state):
    for name in TRACKING:
        np.testing.assert_allclose(term(name)(state), 1.0, atol=1e-6, err_msg=name)


def test_anchor_position_reward_follows_the_gaussian_kernel(state):
    a = state.anchor
    state.body_pos_w = state.body_pos_w.copy()
    state.body_pos_w[:, a, 0] += np.array([0.0, 0.1, 0.3])
    r = term("motion_global_anchor_position", std=0.3)(state)
    np.testing.assert_allclose(r, np.exp(-np.array([0.0, 0.01, 0.09]) / 0.09), rtol=1e-9)


def test_anchor_orientation_reward_uses_the_geodesic_angle(state):
    a = state.anchor
    state.body_quat_w = state.body_quat_w.copy()
    state.body_quat_w[1, a] = quat_mul(axis_angle_to_quat(np.array([0.0, 0.0, 0.2])), state.body_quat_w[1, a])
    r = term("motion_global_anchor_orientation", std=0.4)(state)
    np.testing.assert_allclose(r, [1.0, np.exp(-0.04 / 0.16), 1.0], rtol=1e-6)


def test_relative_body_position_ignores_global_drift_but_not_pose_errors(state):
    state.body_pos_w = state.body_pos_w.copy()
    state.body_pos_w[0] += np.array([0.7, -0.4, 0.0])  # the whole robot slid in the plane
    state.update_relative()
    r = term("motion_relative_body_position")(state)
    assert r[0] == pytest.approx(1.0, abs=1e-9)
    assert term("motion_global_anchor_position")(state)[0] < 0.1  # the global term does see it
    hand = state.body_index(["left_wrist_yaw_link"])[0]
    state.body_pos_w[1, hand, 2] += 0.3
    r = term("motion_relative_body_position", std=0.3)(state)
    np.testing.assert_allclose(r[1], np.exp(-(0.09 / len(state.body_names)) / 0.09), rtol=1e-6)


def test_relative_body_orientation_and_body_subset(state):
    hand = state.body_index(["right_wrist_yaw_link"])[0]
    state.body_quat_w = state.body_quat_w.copy()
    state.body_quat_w[2, hand] = quat_mul(axis_angle_to_quat(np.array([0.5, 0.0, 0.0])), state.body_quat_w[2, hand])
    only = term("motion_relative_body_orientation", std=0.4, bodies=["right_wrist_yaw_link"])(state)
    np.testing.assert_allclose(only, [1.0, 1.0, np.exp(-0.25 / 0.16)], rtol=1e-6)
    other = term("motion_relative_body_orientation", bodies=["pelvis"])(state)
    np.testing.assert_allclose(other, 1.0, atol=1e-9)


def test_body_velocity_rewards(state):
    state.body_lin_vel_w = state.body_lin_vel_w + np.array([1.0, 0.0, 0.0])
    np.testing.assert_allclose(term("motion_global_body_linear_velocity", std=1.0)(state), np.exp(-1.0), rtol=1e-6)
    state.body_ang_vel_w = state.body_ang_vel_w + np.array([0.0, 0.0, 3.14])
    np.testing.assert_allclose(term("motion_global_body_angular_velocity", std=3.14)(state), np.exp(-1.0), rtol=1e-6)


def test_action_rate_all_and_subset(state):
    state.prev_action = np.zeros((3, 29))
    state.action = np.zeros((3, 29))
    knee = state.joint_names.index("left_knee_joint")
    state.action[0, knee] = 0.5
    state.action[1, 0] = 1.0
    np.testing.assert_allclose(term("action_rate")(state), [0.25, 1.0, 0.0])
    np.testing.assert_allclose(term("action_rate", joints=[".*_knee_joint"])(state), [0.25, 0.0, 0.0])


def test_dof_position_limits_uses_soft_limits(state):
    j = state.joint_names.index("left_knee_joint")
    lo, hi = state.joint_limits[j]
    soft_hi = 0.5 * (lo + hi) + 0.45 * (hi - lo)
    state.joint_pos = state.joint_pos.copy()
    state.joint_pos[:, :] = 0.5 * (state.joint_limits[:, 0] + state.joint_limits[:, 1])
    state.joint_pos[0, j] = soft_hi + 0.1
    state.joint_pos[1, j] = soft_hi - 0.01
    np.testing.assert_allclose(term("dof_position_limits", soft_ratio=0.9)(state), [0.1, 0.0, 0.0], atol=1e-9)


def test_undesired_contacts_counts_bodies_above_threshold(state):
    f = np.zeros_like(state.contact_force_w)
    pelvis = state.contact_index(["pelvis"])[0]
    foot = state.contact_index(["left_ankle_roll_link"])[0]
    f[0, pelvis] = [0, 0, 50.0]
    f[1, foot] = [0, 0, 300.0]  # feet are excluded by default
    f[2, pelvis] = [0, 0, 0.5]  # below threshold
    state.contact_force_w = f
    np.testing.assert_allclose(term("undesired_contacts", threshold=1.0)(state), [1.0, 0.0, 0.0])


def test_feet_slip_only_counts_loaded_feet(state):
    lf = state.body_index(["left_ankle_roll_link"])[0]
    c = state.contact_index(["left_ankle_roll_link"])[0]
    v = np.zeros_like(state.body_lin_vel_w)
    v[:, lf] = [0.3, 0.4, 0.0]  # 0.5 m/s horizontally
    state.body_lin_vel_w = v
    f = np.zeros_like(state.contact_force_w)
    f[0, c, 2] = 100.0
    f[1, c, 2] = 5.0  # below the 8 N threshold
    state.contact_force_w = f
    np.testing.assert_allclose(term("feet_slip")(state), [np.sqrt(0.5), 0.0, 0.0], rtol=1e-9)


def test_a_standing_robot_on_the_floor_has_loaded_feet(make_env):
    env = make_env(num_envs=1)
    exact_reset(env, 0)
    for _ in range(5):
        env.advance(np.zeros((1, 29)))
    fz = env.state.contact_force_w[0, env.state.contact_index(["left_ankle_roll_link", "right_ankle_roll_link"]), 2]
    assert np.abs(fz).sum() > 0.5 * 9.81 * 30  # the feet carry most of the ~35 kg robot
