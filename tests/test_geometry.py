import mujoco
import numpy as np

from kfa import geometry as g


def _rand_quats(n, seed=0):
    q = np.random.default_rng(seed).normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def test_quat_mul_and_apply_match_mujoco():
    a, b = _rand_quats(20, 1), _rand_quats(20, 2)
    v = np.random.default_rng(3).normal(size=(20, 3))
    for i in range(20):
        ref = np.zeros(4)
        mujoco.mju_mulQuat(ref, a[i], b[i])
        np.testing.assert_allclose(g.quat_mul(a[i], b[i]), ref, atol=1e-12)
        rv = np.zeros(3)
        mujoco.mju_rotVecQuat(rv, v[i], a[i])
        np.testing.assert_allclose(g.quat_apply(a[i], v[i]), rv, atol=1e-12)
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, a[i])
        np.testing.assert_allclose(g.quat_to_mat(a[i]).ravel(), mat, atol=1e-12)
    np.testing.assert_allclose(g.quat_apply_inv(a, g.quat_apply(a, v)), v, atol=1e-12)


def test_angles_and_axis_angle_round_trip():
    v = np.random.default_rng(4).uniform(-1, 1, size=(50, 3))
    q = g.axis_angle_to_quat(v)
    np.testing.assert_allclose(g.quat_to_axis_angle(q), v, atol=1e-9)
    ident = np.tile([1.0, 0, 0, 0], (50, 1))
    np.testing.assert_allclose(g.quat_angle(ident, q), np.linalg.norm(v, axis=1), atol=1e-7)
    np.testing.assert_allclose(g.quat_angle(q, -q), 0.0, atol=1e-7)  # double cover


def test_yaw_quat_keeps_heading_only():
    q = g.quat_from_euler_xyz(np.array([0.3]), np.array([-0.2]), np.array([1.1]))
    y = g.yaw_quat(q)
    np.testing.assert_allclose(y, g.quat_from_euler_xyz(np.zeros(1), np.zeros(1), np.array([1.1])), atol=1e-12)


def test_angular_velocity_of_constant_rotation():
    w = np.array([0.5, -1.0, 2.0])
    dt = 0.02
    q = g.axis_angle_to_quat(np.outer(np.arange(30) * dt, w))
    np.testing.assert_allclose(g.angular_velocity_from_quats(q, dt), np.tile(w, (30, 1)), atol=1e-9)


def test_slerp_endpoints_and_midpoint():
    a = g.axis_angle_to_quat(np.array([0.0, 0.0, 0.0]))
    b = g.axis_angle_to_quat(np.array([0.0, 0.0, 1.0]))
    np.testing.assert_allclose(g.slerp(a, b, 0.0), a, atol=1e-12)
    np.testing.assert_allclose(g.slerp(a, b, 1.0), b, atol=1e-12)
    np.testing.assert_allclose(g.quat_to_axis_angle(g.slerp(a, b, 0.5)), [0, 0, 0.5], atol=1e-9)


def test_first_two_columns_of_identity():
    np.testing.assert_allclose(g.mat_first_two_columns(np.array([1.0, 0, 0, 0])), [1, 0, 0, 1, 0, 0])
