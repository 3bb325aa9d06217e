import numpy as np

from kfa.env.reference import Reference
from kfa.geometry import quat_angle, quat_apply
from kfa.plugins.init_state.reference import Params, ReferenceInitState


def test_reference_init_noise_is_bounded_and_scale_zero_is_exact(robot, default_motion):
    ref = Reference.build(robot, default_motion, 0.02)
    t0 = np.full(2000, 123)
    init = ReferenceInitState(Params(), robot, ref, np.random.default_rng(0))
    qpos, qvel = init.sample(t0)
    dp = qpos[:, :3] - ref.root_pos[123]
    assert np.all(np.abs(dp) <= [0.05, 0.05, 0.01]) and np.abs(dp[:, 0]).max() > 0.045
    dj = qpos[:, robot.qpos_adr] - ref.joint_pos[123]
    assert np.abs(dj).max() <= 0.1 + 1e-12
    lo, hi = robot.joint_range.T
    assert np.all(qpos[:, robot.qpos_adr] >= lo) and np.all(qpos[:, robot.qpos_adr] <= hi)
    ang = quat_angle(qpos[:, 3:7], np.broadcast_to(ref.root_quat[123], (2000, 4)))
    assert ang.max() <= np.linalg.norm([0.1, 0.1, 0.2]) + 1e-9 and ang.max() > 0.1
    assert np.abs(qvel[:, :3] - ref.root_lin_vel[123]).max() <= 0.1 + 1e-12
    exact = ReferenceInitState(Params(scale=0.0), robot, ref, np.random.default_rng(0))
    qpos0, qvel0 = exact.sample(t0[:3])
    np.testing.assert_allclose(qpos0[:, robot.qpos_adr], np.tile(ref.joint_pos[123], (3, 1)))
    np.testing.assert_allclose(qpos0[:, :3], np.tile(ref.root_pos[123], (3, 1)))


def test_velocities_are_the_reference_ones_in_the_world_frame(robot, default_motion):
    ref = Reference.build(robot, default_motion, 0.02)
    t0 = np.full(500, 300)
    only_orientation = Params(joint_pos=0.0, root_pos=[0, 0, 0], root_lin_vel=[0, 0, 0], root_ang_vel=0.0)
    qpos, qvel = ReferenceInitState(only_orientation, robot, ref, np.random.default_rng(1)).sample(t0)
    ang_w = quat_apply(qpos[:, 3:7], qvel[:, 3:6])  # MuJoCo free-joint angular velocity is in the root frame
    np.testing.assert_allclose(ang_w, np.broadcast_to(quat_apply(ref.root_quat[300], ref.root_ang_vel_b[300]), ang_w.shape),
                               atol=1e-9)
    np.testing.assert_allclose(qvel[:, robot.qvel_adr], np.broadcast_to(ref.joint_vel[300], (500, 29)))
    noisy = ReferenceInitState(Params(), robot, ref, np.random.default_rng(2)).sample(t0)
    dw = quat_apply(noisy[0][:, 3:7], noisy[1][:, 3:6]) - quat_apply(ref.root_quat[300], ref.root_ang_vel_b[300])
    assert np.abs(dw).max() <= 0.1 + 1e-9 and np.abs(dw).max() > 0.09
