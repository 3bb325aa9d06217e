import numpy as np
import pytest
import torch

from conftest import exact_reset
from kfa.plugins.algorithm._rsl_vecenv import RslVecEnv


def test_step_shapes_and_finite_outputs(make_env):
    env = make_env(num_envs=4)
    res = env.step(np.zeros((4, 29)))
    assert res.reward.shape == (4,) and res.terminated.dtype == bool
    assert all(np.isfinite(v).all() for v in res.obs.values())


def test_reference_replay_tracks_at_first_then_falls(make_env):
    """Sending the reference angles as PD targets: tracked for a few steps, a failure within 3 s."""
    env = make_env(num_envs=2, training=False)
    exact_reset(env, 0)
    first_done = None
    for k in range(150):
        a = (env.state.ref_joint_pos - env.robot.default_joint_pos) / env.action_scale
        res = env.step(a)
        if k < 5:
            assert not res.terminated.any()
        if res.terminated.any() and first_done is None:
            first_done = k
    assert first_done is not None and first_done < 150


def test_time_outs_are_separate_from_failures(make_env):
    env = make_env(["env.episode_length_s=0.1", "~termination.terms.bad_tracking"], num_envs=2)
    exact_reset(env, 0)
    outs = [env.step(np.zeros((2, 29))) for _ in range(5)]
    assert not any(o.terminated.any() for o in outs)
    assert outs[-1].truncated.all() and not any(o.truncated.any() for o in outs[:-1])
    assert outs[-1].info["log"]["Episode_Termination/time_out"] == 1.0
    assert (env.state.episode_step == 0).all()  # auto-reset


def test_end_of_motion_is_a_time_out(make_env, default_motion):
    env = make_env(["~termination.terms.bad_tracking"], num_envs=1)
    last = env.ref.num_frames - 1
    exact_reset(env, last - 2)
    r1 = env.step(np.zeros((1, 29)))
    r2 = env.step(np.zeros((1, 29)))
    assert not r1.truncated[0] and r2.truncated[0] and not r2.terminated[0]


def test_diverged_simulation_is_reset_counted_and_never_reaches_the_learner(make_env):
    env = make_env(num_envs=3)
    exact_reset(env, 0)
    env.sim.state[1, env.sim.qvel_slice] = np.nan  # a simulation blew up
    res = env.step(np.zeros((3, 29)))
    assert res.terminated[1] and res.info["diverged"][1] and not res.info["diverged"][[0, 2]].any()
    assert env.nonfinite_resets == 1
    assert np.isfinite(env.sim.state).all()
    assert all(np.isfinite(v).all() for v in res.obs.values()) and np.isfinite(res.reward).all()
    assert res.reward[1] == 0.0 and env.state.episode_step[1] == 0


def test_a_sensor_too_large_for_float32_counts_as_diverged(make_env):
    """A finite state can carry sensor values (float64) that overflow the float32 observations."""
    env = make_env(num_envs=3)
    exact_reset(env, 0)
    env.sim.step(np.broadcast_to(env.robot.default_joint_pos, (3, 29)).copy())
    assert not env.sim.diverged(env.cfg.nonfinite_qvel).any()
    env.sim.sensordata[2, 0] = 1e39  # finite in float64, inf in float32
    env.sim.sensordata[0, 1] = np.nan
    mask = env.sim.diverged(env.cfg.nonfinite_qvel)
    assert mask.tolist() == [True, False, True]
    env.sim.sanitize(mask)
    assert np.isfinite(env.sim.sensordata.astype(np.float32)).all()


def test_nan_actions_are_not_applied(make_env):
    env = make_env(num_envs=2)
    a = np.zeros((2, 29))
    a[0, 3] = np.nan
    res = env.step(a)
    assert np.isfinite(env.sim.state).all() and all(np.isfinite(v).all() for v in res.obs.values())


def test_same_seed_same_rollout(make_env):
    def roll(seed):
        env = make_env(num_envs=3, seed=seed)
        rng = np.random.default_rng(0)
        out = [env.obs["policy"].copy()]
        for _ in range(30):
            out.append(env.step(rng.uniform(-0.3, 0.3, size=(3, 29))).obs["policy"].copy())
        return np.stack(out)

    np.testing.assert_array_equal(roll(7), roll(7))
    assert np.abs(roll(7) - roll(8)).max() > 1e-3


def test_rsl_adapter_contract(make_env):
    env = make_env(num_envs=4)
    vec = RslVecEnv(env)
    obs = vec.get_observations()
    assert set(obs.keys()) == {"policy", "critic"} and obs.batch_size == torch.Size([4])
    obs2, rew, dones, extras = vec.step(torch.zeros(4, 29))
    assert rew.dtype == torch.float32 and dones.shape == (4,) and extras["time_outs"].dtype == torch.bool
    vec.episode_length_buf = torch.tensor([0, 100, 499, 5])
    assert env.state.episode_step.tolist() == [0, 100, 499, 5]
    assert vec.max_episode_length == 500


def test_every_robot_reading_of_a_step_is_one_snapshot(make_env, robot):
    """Joint angles and body poses come from the same instant: FK of the sensed joints from the
    sensed pelvis pose reproduces every sensed body position."""
    import mujoco

    env = make_env(num_envs=2)
    for _ in range(3):
        env.step(np.random.default_rng(0).uniform(-0.3, 0.3, size=(2, 29)))
    s = env.state
    m = robot.model
    d = mujoco.MjData(m)
    d.qpos[0:3] = s.body_pos_w[0, s.root]
    d.qpos[3:7] = s.body_quat_w[0, s.root]
    d.qpos[robot.qpos_adr] = s.joint_pos[0]
    mujoco.mj_kinematics(m, d)
    ids = robot.body_ids(list(s.body_names))
    np.testing.assert_allclose(d.xpos[ids], s.body_pos_w[0], atol=1e-9)


def test_restart_at_the_end_of_the_motion_keeps_the_episode(make_env):
    env = make_env(["env.end_of_motion=restart", "~termination.terms.bad_tracking"], num_envs=1)
    last = env.ref.num_frames - 1
    exact_reset(env, last - 1)
    res = env.step(np.zeros((1, 29)))
    assert not res.truncated[0] and not res.terminated[0]
    assert env.state.episode_step[0] == 1 and env.state.time_idx[0] < last  # a new frame, same episode


def _lying_state(env, t0):
    """A physical fallen state: the reference pose at ``t0`` turned onto its back at 0.15 m."""
    s = exact_reset(env, t0)
    qpos = env.sim.state[:1, env.sim.qpos_slice].copy()
    qpos[0, 2] = 0.15
    qpos[0, 3:7] = [np.cos(np.pi / 4), 0.0, -np.sin(np.pi / 4), 0.0]  # pitched back by 90°
    return qpos, np.zeros((1, env.sim.qvel_slice.stop - env.sim.qvel_slice.start)), s


def test_a_restart_keeps_each_episode_kind_and_a_fallen_robot_where_it_lies(make_env):
    """end_of_motion=restart at the clip's end: a tracking episode is re-initialised at the
    reference of a new frame, a recovery episode stays fallen and only its reference moves on;
    neither is done and neither changes kind."""
    env = make_env(["env.end_of_motion=restart"], num_envs=2)
    last = env.ref.num_frames - 1
    qpos, qvel, _ = _lying_state(env, last - 1)
    exact_reset(env, last - 1)
    env.reset(np.array([1]), np.array([last - 1]), states=(qpos, qvel))
    assert list(env.state.recovery_episode) == [False, True]
    before = env.sim.state[1, env.sim.qpos_slice].copy()
    res = env.step(np.zeros((2, 29)))
    assert not res.terminated.any() and not res.truncated.any()
    assert list(env.state.recovery_episode) == [False, True]
    assert (env.state.time_idx < last).all() and (env.state.episode_step == 1).all()
    after = env.sim.state[1, env.sim.qpos_slice]
    assert np.abs(after[:3] - before[:3]).max() < 0.05  # one control step of physics, no teleport
    torso = env.state.body_pos_w[:, env.state.anchor, 2]
    assert torso[0] > 0.6 and torso[1] < 0.4  # the tracking robot stands again, the fallen one still lies


def test_beyondmimic_action_scale_option(make_env):
    env = make_env(["env=tracking_beyondmimic_action_scale"], num_envs=1)
    j = env.robot.joint_names.index
    assert env.action_scale[j("left_hip_pitch_joint")] == 0.548 and env.action_scale[j("right_knee_joint")] == 0.351
    assert env.action_scale[j("left_wrist_yaw_joint")] == 0.075 and env.action_scale[j("waist_pitch_joint")] == 0.439


def test_final_obs_are_the_pre_reset_observations(make_env):
    """With final_obs=True, done environments report the observation of the state they ended in
    (computed before the automatic reset), others the step's own observation."""
    env = make_env(["env.observation_noise=false"], num_envs=3, final_obs=True)
    env.reset(np.arange(3), np.array([0, 0, env.ref.num_frames - 2]))
    res = env.step(np.zeros((3, env.num_actions)))
    assert res.truncated[2] and not res.truncated[:2].any()
    final = res.info["final_obs"]
    assert set(final) == set(res.obs)
    for g in final:
        np.testing.assert_array_equal(final[g][:2], res.obs[g][:2])
        assert not np.allclose(final[g][2], res.obs[g][2])  # the reset moved env 2 to a new frame
    plain = make_env(["env.observation_noise=false"], num_envs=3)
    plain.reset(np.arange(3), np.array([0, 0, plain.ref.num_frames - 2]))
    assert "final_obs" not in plain.step(np.zeros((3, plain.num_actions))).info
    assert [n for n, _ in env.observations.layout("policy")][0] == "motion_command"
    assert sum(w for _, w in env.observations.layout("policy")) == res.obs["policy"].shape[1]


def test_episode_length_and_step_share_are_logged_per_episode_kind(make_env):
    """With recovery episodes, every episode log splits length and terminations by kind and gives
    each kind's share of the env-steps since the last log (counted here step by step)."""
    env = make_env(["recovery=grsi", "recovery.fallen.num_states=4", "recovery.fallen.seed=7"], num_envs=8)
    steps = in_recovery = 0
    seen = set()
    for _ in range(80):
        kind = np.asarray(env.state.recovery_episode).copy()
        res = env.step(np.zeros((8, 29)))
        steps, in_recovery = steps + 8, in_recovery + int(kind.sum())
        log = res.info.get("log")
        if log is None:
            continue
        assert log["Episode/step_share/recovery"] == pytest.approx(in_recovery / steps)
        assert log["Episode/step_share/tracking"] == pytest.approx(1 - in_recovery / steps)
        ended = np.flatnonzero(res.terminated | res.truncated)
        for name, sel in (("recovery", kind[ended]), ("tracking", ~kind[ended])):
            key = f"Episode/length_s/{name}"
            assert (key in log) == bool(sel.any())
            if sel.any():
                seen.add(name)
                assert 0 < log[key] <= 80 * env.dt
        steps = in_recovery = 0
    assert seen == {"tracking", "recovery"}  # recovery episodes too: at τ_bad or at the clip's end
