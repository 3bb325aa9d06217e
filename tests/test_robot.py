import mujoco
import numpy as np

from kfa.env.sim import build_sim_model


def test_gains_armature_and_effort_from_config(robot):
    j = robot.joint_names.index
    assert robot.num_joints == 29
    assert robot.kp[j("left_hip_pitch_joint")] == 40.179
    assert robot.kd[j("left_knee_joint")] == 6.309
    # the holosoma model's hip-roll ctrlrange (±88) would clip the 139 N·m limit; kfa's does not
    assert robot.effort[j("left_hip_roll_joint")] == 139.0
    assert robot.effort[j("right_wrist_yaw_joint")] == 5.0
    assert np.isclose(robot.armature[j("waist_yaw_joint")], 0.010178)
    m = robot.model
    a = j("left_hip_roll_joint")
    assert m.actuator_forcerange[a].tolist() == [-139.0, 139.0]
    assert m.actuator_gainprm[a, 0] == -m.actuator_biasprm[a, 1] == robot.kp[a]


def test_pd_torque_is_clipped_at_effort_limit(robot):
    m = robot.model
    d = mujoco.MjData(m)
    d.qpos[:] = robot.default_qpos()
    d.ctrl[:] = robot.default_joint_pos
    i = robot.joint_names.index("left_hip_roll_joint")
    d.ctrl[i] += 5.0  # huge error: kp·5 ≈ 495 N·m
    mujoco.mj_forward(m, d)
    assert np.isclose(d.actuator_force[i], 139.0)
    d.ctrl[i] = robot.default_joint_pos[i] + 0.1
    mujoco.mj_forward(m, d)
    assert np.isclose(d.actuator_force[i], robot.kp[i] * 0.1, rtol=1e-6)


def test_default_pose(robot):
    q = dict(zip(robot.joint_names, robot.default_joint_pos))
    assert q["left_knee_joint"] == 0.669 and q["right_shoulder_roll_joint"] == -0.2 and q["waist_yaw_joint"] == 0.0
    assert robot.default_qpos()[2] == 0.76


def test_every_collision_geom_touches_the_floor(robot):
    """A robot lying on its back must rest on the floor (holosoma's floor only touched the feet)."""
    model, layout = build_sim_model(robot, 0.005)
    d = mujoco.MjData(model)
    q = robot.default_qpos()
    q[2] = 0.12
    q[3:7] = [np.cos(np.pi / 4), 0, -np.sin(np.pi / 4), 0]  # pitched back 90°: lying supine
    d.qpos[:] = q
    d.ctrl[:] = robot.default_joint_pos
    for _ in range(400):
        mujoco.mj_step(model, d)
    assert d.qpos[2] > 0.03, "the pelvis sank through the floor"
    floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    touching = {model.body(model.geom_bodyid[c.geom[1] if c.geom[0] == floor else c.geom[0]]).name
                for c in d.contact[: d.ncon] if floor in (c.geom[0], c.geom[1])}
    assert touching & {"pelvis", "torso_link"}, touching
