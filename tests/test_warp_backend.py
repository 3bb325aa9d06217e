"""The MuJoCo Warp backend (``env.backend=mujoco_warp``) against CPU MuJoCo, on CPU warp.

Parity: 4 worlds, 100 control steps (2 s) from the same initial states and PD targets. The
tolerances are about 10× (3× at the diverging step 100) what was measured on this machine
(mujoco-warp 4.0.0, mujoco 4.0.1; docs/config.md "Simulation backends"): a stiff-PD G1 standing (kp ×10, so it stands open loop)
differed by at most 2.2e-4 rad / 1.4e-4 m; open-loop replays of four reference frames by 1.8e-6 rad
over the first 50 steps and 0.035 rad / 6 mm at step 100, after one world fell and contacts
diverged. With mujoco-warp 4.1.0 (mujoco 4.1.0) three of the four replays still agree to 2e-6 rad
over 50 steps; the one from frame 150, a crouch whose left-foot contacts open and close at the
margin (the contact sets differ from the second step on), drifts from step 10 and reaches
0.023 rad / 7 mm by step 35, inside the 100-step bounds. The first warp step compiles the kernels (about 35 s here, then cached on disk).
``KFA_WARP_DEVICE=cuda`` runs the warp side on a GPU (benchmarks/gpu_check.sh).
"""

import os
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("mujoco_warp", reason="the gpu extra (pip install -e '.[gpu]') is not installed")

from kfa.env.reference import Reference  # noqa: E402
from kfa.env.sim import BatchedSim, build_sim_model  # noqa: E402
from kfa.env.sim_warp import SimOverflowError, WarpSim  # noqa: E402
from kfa.errors import ConfigError  # noqa: E402
from kfa.robot import set_pd_gains  # noqa: E402

N, T = 4, 100
DEVICE = os.environ.get("KFA_WARP_DEVICE", "cpu")


@pytest.fixture(scope="module")
def stiff(robot):
    model, layout = build_sim_model(robot, 0.005)
    set_pd_gains(model, robot.kp * 10, robot.kd * np.sqrt(10), robot.effort)
    return model, layout


@pytest.fixture(scope="module")
def sims(stiff):
    model, _ = stiff
    cpu, warp = BatchedSim(model, N, 4, 1), WarpSim(model, N, 4, DEVICE)
    yield cpu, warp
    cpu.close()
    warp.close()


def _rollout(sim, layout, q0, v0, targets):
    sim.set_state(np.arange(N), q0, v0)
    joints, pos, quat = [], [], []
    for k in range(T):
        sim.step(targets(k))
        sd = sim.sensordata if isinstance(sim.sensordata, np.ndarray) else sim.sensordata.cpu().numpy().astype(float)
        joints.append(sd[:, layout.joint_pos])
        pos.append(sd[:, layout.pos])
        quat.append(sd[:, layout.quat])
    return np.array(joints), np.array(pos), np.array(quat)


def _errors(a, b):
    dj = np.abs(a[0] - b[0]).max(axis=(1, 2))
    dp = np.linalg.norm(a[1] - b[1], axis=-1).max(axis=(1, 2))
    dq = np.abs(1.0 - np.abs(np.sum(a[2] * b[2], axis=-1))).max(axis=(1, 2))
    return dj, dp, dq


def test_a_standing_robot_stands_alike_on_both(robot, stiff, sims):
    rng = np.random.default_rng(0)
    q0 = np.tile(robot.default_qpos(), (N, 1))
    q0[:, 7:] += rng.normal(0.0, 0.05, (N, robot.num_joints))
    hold = lambda k: np.tile(robot.default_joint_pos, (N, 1))  # noqa: E731
    a, b = (_rollout(s, stiff[1], q0, np.zeros((N, stiff[0].nv)), hold) for s in sims)
    dj, dp, dq = _errors(a, b)
    assert dj.max() < 2e-3 and dp.max() < 1e-3 and dq.max() < 1e-5, (dj.max(), dp.max(), dq.max())
    assert (a[1][-1, :, 0, 2] > 0.7).all() and (b[1][-1, :, 0, 2] > 0.7).all()  # the pelvis is still up


def test_body_forces_act_alike_on_both(robot, stiff):
    """set_body_forces (the get-up assist's upward push, kfa.env.assist): the same world-frame forces
    on pelvis and torso move a standing robot alike on both backends over 0.5 s, and they do move
    it (1.35 m·g in all lifts it off the floor)."""
    model, layout = stiff
    sims = BatchedSim(model, N, 4, 1), WarpSim(model, N, 4, DEVICE)
    try:
        ids = np.array([model.body("pelvis").id, model.body("torso_link").id])
        force = np.zeros((N, 2, 3))
        force[:, :, 2] = float(model.body_mass.sum()) * 9.81 * np.array([0.0, 0.225, 0.45, 0.675])[:, None]
        pelvis = []
        for s in sims:
            s.set_state(np.arange(N), np.tile(robot.default_qpos(), (N, 1)), np.zeros((N, model.nv)))
            s.set_body_forces(ids, force)
            for _ in range(25):
                s.step(np.tile(robot.default_joint_pos, (N, 1)))
            sd = s.sensordata if isinstance(s.sensordata, np.ndarray) else s.sensordata.cpu().numpy().astype(float)
            pelvis.append(sd[:, layout.pos][:, 0, 2])  # the first tracked body: the pelvis
        np.testing.assert_allclose(pelvis[1], pelvis[0], atol=2e-3)
        lift = pelvis[0] - pelvis[0][0]
        assert lift[3] > 0.3 and abs(lift[1]) < 0.01, lift
    finally:
        for s in sims:
            s.close()


def test_reference_replays_agree_until_contacts_diverge(robot, default_motion, stiff, sims):
    ref = Reference.build(robot, default_motion, 0.02)
    t0 = np.array([0, 150, 300, 450])
    v0 = np.zeros((N, stiff[0].nv))
    v0[:, :3], v0[:, 3:6], v0[:, 6:] = ref.root_lin_vel[t0], ref.root_ang_vel_b[t0], ref.joint_vel[t0]
    follow = lambda k: ref.joint_pos[np.minimum(t0 + k, ref.num_frames - 1)]  # noqa: E731
    a, b = (_rollout(s, stiff[1], ref.qpos(robot)[t0], v0, follow) for s in sims)
    dj, dp, dq = _errors(a, b)
    per_world = np.maximum(np.abs(a[0] - b[0])[:50].max(axis=(0, 2)),
                           np.linalg.norm(a[1] - b[1], axis=-1)[:50].max(axis=(0, 2)))
    assert np.sort(per_world)[:3].max() < 1e-3, per_world  # all but a marginal-contact world agree to float32
    assert dj.max() < 0.1 and dp.max() < 0.02 and dq.max() < 1e-3, (dj.max(), dp.max(), dq.max())


def test_the_env_gives_the_same_rewards_and_observations(make_env):
    envs = [make_env(["+experiment=ablation_beyondmimic", f"env.backend={b}", f"env.device={DEVICE}"], num_envs=N,
                     training=False) for b in ("mujoco", "mujoco_warp")]
    import torch

    assert envs[0].xp is np and isinstance(envs[1].state.body_pos_w, torch.Tensor)
    rng = np.random.default_rng(1)
    for _ in range(10):
        actions = rng.normal(0.0, 0.3, (N, envs[0].num_actions))
        r_cpu, r_warp = (e.step(actions) for e in envs)
        assert isinstance(r_warp.reward, torch.Tensor) and r_warp.obs["policy"].dtype == torch.float32
        np.testing.assert_allclose(r_warp.reward.cpu().numpy(), r_cpu.reward, atol=5e-3)
        np.testing.assert_allclose(r_warp.obs["policy"].cpu().numpy(), r_cpu.obs["policy"], atol=2e-2)
        np.testing.assert_array_equal(r_warp.terminated.cpu().numpy(), r_cpu.terminated)


def test_domain_randomisation_is_the_same_on_both(robot, default_motion):
    """domain_rand=kfa_authors: the same variant draws, the warp worlds carry their variant's model
    fields, the PD-target offsets and delays are mirrored on the device, and the env agrees."""
    import torch

    from conftest import compose
    from kfa.env.tracking_env import TrackingEnv, env_config

    envs = []
    for backend in ("mujoco", "mujoco_warp"):
        cfg = compose(["compute=smoke", "+experiment=ablation_beyondmimic", "domain_rand=kfa_authors",
                       f"env.backend={backend}", f"env.device={DEVICE}"])
        envs.append(TrackingEnv.from_config(robot, default_motion, env_config(cfg.env, num_envs=N, num_threads=1), cfg.reward,
                                            cfg.termination, cfg.observation, cfg.sampler, cfg.init_state, seed=4,
                                            training=True, recovery=cfg.recovery, domain_rand=cfg.domain_rand))
    cpu, warp = envs
    try:
        ev = warp.events
        assert set(warp.sim._fields) == set(ev.pool.fields) - {"geom_priority"}  # one priority for all worlds
        assert {"geom_friction", "geom_solref", "body_ipos", "actuator_gainprm"} <= set(warp.sim._fields)
        rng = np.random.default_rng(2)
        for _ in range(15):
            np.testing.assert_array_equal(warp.events.variant, cpu.events.variant)
            for k, view in warp.sim._fields.items():
                want = ev.pool.fields[k][ev.variant].reshape(tuple(view.shape))
                np.testing.assert_allclose(view.cpu().numpy(), want, rtol=1e-6, err_msg=k)
            np.testing.assert_allclose(ev._dev["offset"].cpu().numpy(), ev.target_offset, atol=1e-7)
            np.testing.assert_array_equal(ev._dev["delay"].cpu().numpy(), ev.action_delay)
            actions = rng.normal(0.0, 0.3, (N, cpu.num_actions))
            r_cpu, r_warp = cpu.step(actions), warp.step(actions)
            assert isinstance(r_warp.reward, torch.Tensor)
            np.testing.assert_allclose(r_warp.reward.cpu().numpy(), r_cpu.reward, atol=5e-3)
            np.testing.assert_array_equal(r_warp.terminated.cpu().numpy() | r_warp.truncated.cpu().numpy(),
                                          r_cpu.terminated | r_cpu.truncated)
    finally:
        for e in envs:
            e.close()


def test_contact_overflow_is_reported_with_the_setting_to_raise(robot):
    model, _ = build_sim_model(robot, 0.005)
    sim = WarpSim(model, 2, 4, DEVICE, nconmax=1, njmax=384)
    q = np.tile(robot.default_qpos(), (2, 1))
    q[:, 2] = 0.1  # lying in the floor: many contacts
    sim.set_state(np.arange(2), q, np.zeros((2, model.nv)))
    with pytest.raises(SimOverflowError, match=r"in \d of 2 envs: .*env\.nconmax=1"):
        sim.step(np.tile(robot.default_joint_pos, (2, 1)))


def test_bad_backend_settings_are_one_line(make_env):
    with pytest.raises(ConfigError, match=r"env\.backend: expected one of \['mujoco', 'mujoco_warp', 'auto'\], got 'physx'"):
        make_env(["env.backend=physx"], num_envs=1)
    with pytest.raises(ConfigError, match=r"env\.device: expected cpu, cuda or cuda:<n>, got 'tpu'"):
        make_env(["env.backend=mujoco_warp", "env.device=tpu"], num_envs=1)


def test_without_the_extra_the_error_says_what_to_install(tmp_path):
    code = ("import sys; sys.modules['mujoco_warp'] = None\n"
            "from kfa.env.sim_warp import import_warp\n"
            "try:\n    import_warp()\nexcept Exception as e:\n    print(type(e).__name__, e)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120).stdout
    assert out.startswith("ConfigError env.backend=mujoco_warp: mujoco_warp is not installed; pip install -e '.[gpu]'"), out


def test_the_rsl_rl_adapter_passes_tensors_through(make_env):
    """rsl-rl's VecEnv on a warp env: actions, observations, rewards and episode lengths stay torch."""
    import torch

    from kfa.plugins.algorithm._rsl_vecenv import RslVecEnv

    env = make_env(["+experiment=ablation_beyondmimic", "env.backend=mujoco_warp", f"env.device={DEVICE}"], num_envs=N)
    vec = RslVecEnv(env, device=DEVICE)
    vec.episode_length_buf = torch.tensor([0, 5, 9, 499], device=DEVICE)
    assert isinstance(env.state.episode_step, torch.Tensor) and env.state.episode_step.tolist() == [0, 5, 9, 499]
    obs, rew, done, extras = vec.step(torch.zeros((N, env.num_actions), device=DEVICE))
    assert obs["policy"].dtype == torch.float32 and rew.shape == (N,) and done.dtype == torch.bool
    assert extras["time_outs"].tolist() == [False, False, False, True]  # 500 steps = 10 s: a time-out
    assert vec.episode_length_buf.tolist() == [1, 6, 10, 0]


@pytest.mark.slow
def test_training_runs_on_warp_and_evaluates_on_cpu_mujoco(tmp_path):
    """A smoke training of the full method on CPU warp with domain randomisation (host-side fallen
    starts, FastSAC's time-out bootstrapping from final_obs tensors), evaluated on CPU MuJoCo."""
    import json

    from conftest import run_kfa
    from omegaconf import OmegaConf

    out = tmp_path / "run"
    res = run_kfa(["+experiment=kfa", "compute=smoke", "algo=fast_sac", "env.backend=mujoco_warp",
                   "domain_rand=kfa_authors", "eval.video=false", "eval.plot=false", f"hydra.run.dir={out}"], cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    assert OmegaConf.load(out / "resolved_config.yaml").env.backend == "mujoco_warp"
    m = json.loads((out / "metrics.json").read_text())
    assert m["num_trials"] == 2 and len(m["trials"]) == 2 and (out / "policy.onnx").is_file()
    rows = [json.loads(x) for x in (out / "train" / "metrics.jsonl").read_text().splitlines()]
    assert rows and all(np.isfinite(v) for r in rows for v in r.values() if isinstance(v, float))
