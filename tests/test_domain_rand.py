"""Domain randomisation (``domain_rand``, event plugins, kfa.env.events) on real MuJoCo: each event
changes what it should and only for the environments concerned, the pool of model variants is what
rollout steps, draws are seeded, evaluation is not randomised, bad input is one line, and a smoke
training runs with ``domain_rand=kfa_authors``."""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest
from mujoco import rollout

from conftest import REPO, compose, run_kfa
from warm_process import run_module
from kfa.env.sim import STATE_SPEC
from kfa.errors import ConfigError
from kfa.geometry import quat_apply

AUTHORS_EVENTS = {"friction", "restitution", "torso_com", "pd_gains", "joint_pos_bias", "action_delay", "push"}


@pytest.fixture
def dr_env(robot, default_motion):
    """TrackingEnvs with the given ``domain_rand.events`` (smoke config, one thread); closed afterwards."""
    from kfa.env.tracking_env import TrackingEnv, env_config

    made = []

    def factory(events, num_envs=8, num_variants=4, seed=0, training=True):
        cfg = compose(["compute=smoke"])
        env = TrackingEnv.from_config(robot, default_motion, env_config(cfg.env, num_envs=num_envs, num_threads=1), cfg.reward,
                                      cfg.termination, cfg.observation, cfg.sampler, cfg.init_state, seed=seed, training=training,
                                      recovery=cfg.recovery, domain_rand={"num_variants": num_variants, "events": events})
        made.append(env)
        return env

    yield factory
    for e in made:
        e.close()


def _authors_events():
    from omegaconf import OmegaConf

    return OmegaConf.to_container(compose(["domain_rand=kfa_authors"]).domain_rand.events, resolve=True)


def _drop_rebound(model, solref, solimp, speed=1.0):
    """Restitution of a ball dropped onto a floor with this contact ``solref``/``solimp``, at the
    model's timestep and integrator (an independent MuJoCo scene)."""
    xml = (f'<mujoco><option timestep="{model.opt.timestep}"/><worldbody>'
           f'<geom type="plane" size="0 0 0.05" solref="{solref[0]} {solref[1]}" solimp="{" ".join(map(str, solimp))}"/>'
           f'<body><freejoint/><geom type="sphere" size="0.05" mass="2" solref="{solref[0]} {solref[1]}" '
           f'solimp="{" ".join(map(str, solimp))}"/></body></worldbody></mujoco>')
    m = mujoco.MjModel.from_xml_string(xml)
    m.opt.integrator = model.opt.integrator
    d = mujoco.MjData(m)
    d.qpos[2], d.qvel[2] = 0.0505, -speed
    up = 0.0
    for _ in range(100):
        mujoco.mj_step(m, d)
        up = max(up, d.qvel[2])
    return up / speed


def test_friction_and_restitution_variants_are_in_range_and_rollout_steps_each_env_with_its_variant(dr_env):
    env = dr_env({"friction": {}, "restitution": {}}, num_envs=8, num_variants=4)
    ev, pool, base = env.events, env.events.pool, env.sim.model
    floor, pairs = ev.floor_geom, ev.floor_pairs
    assert len(pairs) == 14 and pool.num_variants == 4 and len(pool.models) == 4
    mu = np.array([m.geom_friction[floor, 0] for m in pool.models])
    assert ((mu >= 0.3) & (mu <= 1.6)).all() and len(np.unique(mu)) == 4
    np.testing.assert_array_equal(mu, pool.values["friction"])
    e0_floor = _drop_rebound(base, base.geom_solref[floor], base.geom_solimp[floor])
    e0_feet = _drop_rebound(base, base.pair_solref[pairs[0]], base.pair_solimp[pairs[0]])
    assert 0.1 < e0_floor < 0.2 and 0.15 < e0_feet < 0.3  # the nominal soft contacts already rebound a little
    assert base.geom_friction[floor, 0] == 1.0 and base.geom_priority[floor] == 0  # variants are copies
    for k, m in enumerate(pool.models):
        assert m is not base and m.geom_priority[floor] == 1
        np.testing.assert_array_equal(m.pair_friction[pairs, :2], mu[k])  # the feet pairs, both directions
        np.testing.assert_array_equal(m.pair_friction[pairs, 2:], base.pair_friction[pairs, 2:])
        others = np.delete(np.arange(base.ngeom), floor)  # robot geoms keep theirs (self-contacts untouched)
        np.testing.assert_array_equal(m.geom_friction[others], base.geom_friction[others])
        np.testing.assert_array_equal(m.geom_solref[others], base.geom_solref[others])
        e = pool.values["restitution"][k]
        assert 0.0 <= e <= 0.5
        # direct form (-k, -b) at the nominal stiffness (1 / timeconst^2), damping at most the nominal 2 / timeconst
        assert m.geom_solref[floor, 0] == pytest.approx(-1 / 0.02 ** 2) and 0 < -m.geom_solref[floor, 1] <= 100 + 1e-9
        np.testing.assert_allclose(m.pair_solref[pairs, 0], -1 / 0.01 ** 2)
        assert (-m.pair_solref[pairs, 1] <= 200 + 1e-9).all()
        # an independent drop on the variant's contacts rebounds with the sampled e, or the nominal e0 if larger
        floor_e = _drop_rebound(m, m.geom_solref[floor], m.geom_solimp[floor])
        feet_e = _drop_rebound(m, m.pair_solref[pairs[0]], m.pair_solimp[pairs[0]])
        assert floor_e == pytest.approx(max(e, e0_floor), abs=0.02), (e, floor_e)
        assert feet_e == pytest.approx(max(e, e0_feet), abs=0.02), (e, feet_e)
        assert pool.values["restitution_floor"][k] == pytest.approx(floor_e, abs=0.02)
    # env -> variant mapping: the list rollout receives
    for i in range(env.num_envs):
        assert env.sim.models[i] is pool.models[ev.variant[i]]
    # rollout steps env 0 with its variant's model: a manual rollout with that model gives the same state
    i = 0
    other = next(k for k in range(4) if k != ev.variant[i])
    start = env.sim.state[i].copy()
    actions = np.zeros((env.num_envs, env.num_actions))
    ctrl = np.broadcast_to(env.robot.default_joint_pos, (1, env.sim.decimation, env.sim.model.nu)).copy()
    outs = {}
    for k in (ev.variant[i], other):
        st = np.zeros((1, env.sim.decimation, env.sim.nstate))
        rollout.rollout([pool.models[k]], mujoco.MjData(base), start[None], ctrl, nstep=env.sim.decimation, state=st)
        outs[k] = st[0, -1]
    env.advance(actions)
    np.testing.assert_array_equal(env.sim.state[i], outs[ev.variant[i]])
    assert not np.array_equal(outs[ev.variant[i]], outs[other])  # another variant is other physics
    # a reset draws variants for those environments only
    before = list(env.sim.models)
    variant_before = ev.variant.copy()
    env.reset(np.array([1, 2, 3, 4, 5]))
    keep = [0, 6, 7]
    assert all(env.sim.models[j] is before[j] for j in keep)
    np.testing.assert_array_equal(ev.variant[keep], variant_before[keep])
    assert all(env.sim.models[j] is pool.models[ev.variant[j]] for j in range(8))


def test_torso_com_offset_moves_only_that_body_s_centre_of_mass(dr_env):
    env = dr_env({"torso_com": {}}, num_envs=4, num_variants=6)
    pool, base = env.events.pool, env.sim.model
    torso = mujoco.mj_name2id(base, mujoco.mjtObj.mjOBJ_BODY, "torso_link")
    half = np.array([0.025, 0.05, 0.05])
    d0 = mujoco.MjData(base)
    mujoco.mj_forward(base, d0)
    for k, m in enumerate(pool.models):
        delta = m.body_ipos[torso] - base.body_ipos[torso]
        assert (np.abs(delta) <= half).all() and np.abs(delta).max() > 0
        np.testing.assert_allclose(delta, pool.values["torso_com"][k])
        others = np.delete(np.arange(base.nbody), torso)
        np.testing.assert_array_equal(m.body_ipos[others], base.body_ipos[others])
        np.testing.assert_array_equal(m.body_mass, base.body_mass)
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        np.testing.assert_allclose(d.xipos[torso] - d0.xipos[torso], d0.xmat[torso].reshape(3, 3) @ delta, atol=1e-12)
    # the whole-robot CoM sensor of each environment is its variant's (set at the reset by mj_forward)
    root = mujoco.mj_name2id(base, mujoco.mjtObj.mjOBJ_BODY, "pelvis")
    for i in range(env.num_envs):
        com = {}
        for name, m in (("variant", pool.models[env.events.variant[i]]), ("nominal", base)):
            d = mujoco.MjData(m)
            mujoco.mj_setState(m, d, env.sim.state[i], STATE_SPEC)
            mujoco.mj_forward(m, d)
            com[name] = d.subtree_com[root].copy()
        np.testing.assert_allclose(env.sim.sensordata[i, env.layout.com], com["variant"], atol=1e-12)
        assert np.abs(com["variant"] - com["nominal"]).max() > 1e-5


def test_pd_gain_scale_changes_the_actuator_force_for_the_same_error(dr_env):
    env = dr_env({"pd_gains": {}}, num_envs=4, num_variants=4)
    pool, base = env.events.pool, env.sim.model
    q = base.qpos0.copy()
    err, qd = 0.01, 0.05

    def force(m):
        d = mujoco.MjData(m)
        d.qpos[:] = q
        d.qvel[6:] = qd
        d.ctrl[:] = q[7:][base.actuator_trnid[:, 0] - 1] + err  # the same PD error on every joint
        mujoco.mj_forward(m, d)
        return d.actuator_force.copy()

    nominal = force(base)
    kp0, kd0 = base.actuator_gainprm[:, 0], -base.actuator_biasprm[:, 2]
    np.testing.assert_allclose(nominal, kp0 * err - kd0 * qd, rtol=1e-9)
    for k, m in enumerate(pool.models):
        s_kp, s_kd = pool.values["kp_scale"][k], pool.values["kd_scale"][k]
        assert ((s_kp >= 0.9) & (s_kp <= 1.1)).all() and ((s_kd >= 0.9) & (s_kd <= 1.1)).all()
        assert len(np.unique(s_kp)) == base.nu  # per joint
        np.testing.assert_allclose(force(m), kp0 * s_kp * err - kd0 * s_kd * qd, rtol=1e-9)
        assert not np.allclose(force(m), nominal)
        np.testing.assert_array_equal(m.actuator_forcerange, base.actuator_forcerange)


def test_joint_position_bias_offsets_the_pd_targets_of_the_reset_envs_only(dr_env):
    env = dr_env({"joint_pos_bias": {}}, num_envs=6)
    ev = env.events
    assert ev.pool is None  # a data event: no model variants
    off = ev.target_offset.copy()
    assert (np.abs(off) <= 0.025).all() and np.abs(off).min() > 0 and not np.allclose(off[0], off[1])
    env.reset(np.array([2, 5]))
    changed = np.flatnonzero((ev.target_offset != off).any(axis=1))
    np.testing.assert_array_equal(changed, [2, 5])
    a = np.full((6, env.num_actions), 0.1)
    env.advance(a)
    nominal = env.robot.default_joint_pos + env.action_scale * a
    np.testing.assert_allclose(env.sim._ctrl[:, 0], nominal + ev.target_offset)  # what rollout received


def test_action_delay_replays_the_previous_action(dr_env, make_env):
    env = dr_env({"action_delay": {}}, num_envs=16)
    delay = env.events.action_delay.copy()
    assert set(delay) == {0, 1}  # both drawn among 16 environments
    plain = make_env(num_envs=16)  # same seed, no events: the same starts
    np.testing.assert_array_equal(env.sim.state, plain.sim.state)
    rng = np.random.default_rng(3)
    a1, a2 = rng.uniform(-0.3, 0.3, (2, 16, env.num_actions))
    late = delay[:, None] == 1
    env.advance(a1)
    plain.advance(np.where(late, 0.0, a1))  # delayed envs first get the default pose (action 0)
    env.advance(a2)
    plain.advance(np.where(late, a1, a2))
    np.testing.assert_array_equal(env.sim.state, plain.sim.state)
    target = env.robot.default_joint_pos + env.action_scale * np.where(late, a1, a2)
    np.testing.assert_allclose(env.sim._ctrl[:, 0], target)
    np.testing.assert_array_equal(env.state.action, a2)  # the policy's own action is what terms see


def test_a_push_changes_exactly_the_root_velocity_of_the_envs_due(dr_env):
    env = dr_env({"push": {"mode": "interval", "interval_range_s": [1.0, 3.0]}}, num_envs=6)
    ev = env.events
    left = ev.time_left["push"]
    assert ((left >= 1.0) & (left <= 3.0)).all()  # first pushes 1-3 s into the episode
    left[:] = 5.0
    left[[1, 4]] = 0.0  # due now
    before = env.sim.state.copy()
    ev.interval()
    after = env.sim.state
    changed = np.flatnonzero((after != before).any(axis=1))
    np.testing.assert_array_equal(changed, [1, 4])
    dq = after - before
    qv = env.sim.qvel_slice
    np.testing.assert_array_equal(dq[:, : qv.start], 0.0)  # time and qpos untouched
    np.testing.assert_array_equal(dq[:, qv.start + 6:], 0.0)  # joint velocities and the rest untouched
    lin, ang_local = dq[[1, 4], qv.start:qv.start + 3], dq[[1, 4], qv.start + 3:qv.start + 6]
    quat = before[[1, 4], 1 + 3:1 + 7]
    np.testing.assert_allclose(lin, ev.last_push[[1, 4], :3], atol=1e-12)
    np.testing.assert_allclose(quat_apply(quat, ang_local), ev.last_push[[1, 4], 3:], atol=1e-9)  # world frame
    half = np.array([0.5, 0.5, 0.2, 0.52, 0.52, 0.78])
    assert (np.abs(ev.last_push[[1, 4]]) <= half).all() and np.abs(ev.last_push[[1, 4]]).min() > 0
    np.testing.assert_array_equal(ev.push_count, [0, 1, 0, 0, 1, 0])
    assert ((left[[1, 4]] >= 1.0) & (left[[1, 4]] <= 3.0)).all()  # re-sampled clocks
    np.testing.assert_array_equal(left[[0, 2, 3, 5]], 5.0 - env.dt)


def test_the_same_seed_gives_the_same_randomisation(dr_env):
    events = _authors_events()
    events["push"]["interval_range_s"] = [0.1, 0.3]  # pushes before the (zero-action) falls end the episodes
    a, b, c = (dr_env(events, num_envs=4, num_variants=4, seed=s) for s in (0, 0, 1))
    for name in ("variant", "target_offset", "action_delay"):
        np.testing.assert_array_equal(getattr(a.events, name), getattr(b.events, name))
    for field in a.events.pool.fields:
        np.testing.assert_array_equal(a.events.pool.fields[field], b.events.pool.fields[field])
    assert not np.array_equal(a.events.pool.fields["geom_friction"], c.events.pool.fields["geom_friction"])
    assert not np.array_equal(a.events.target_offset, c.events.target_offset)
    zeros = np.zeros((4, a.num_actions))
    for _ in range(60):  # 1.2 s: pushes fire, episodes end and reset
        for env in (a, b):
            env.step(zeros)
    np.testing.assert_array_equal(a.sim.state, b.sim.state)
    np.testing.assert_array_equal(a.events.last_push, b.events.last_push)
    assert np.abs(a.events.last_push).sum() > 0


def test_kfa_authors_composes_and_evaluation_envs_are_not_randomised(robot, default_motion):
    from kfa.launch.context import RunContext
    from kfa.launch.schema import validate_config

    cfg = compose(["compute=smoke", "domain_rand=kfa_authors"])
    validate_config(cfg)
    assert set(cfg.domain_rand.events) == AUTHORS_EVENTS and cfg.domain_rand.num_variants == 16
    assert compose(["compute=smoke"]).domain_rand.events == {}  # the default: none
    ctx = RunContext(spec=validate_config(cfg), robot=robot, motion=default_motion, run_dir=None)
    train = ctx.make_env(num_envs=2, training=True)
    evaluation = ctx.make_env(num_envs=2, training=False)
    try:
        assert {t.name for t in train.events.terms} == AUTHORS_EVENTS
        assert evaluation.events is None
        assert all(m is evaluation.sim.model for m in evaluation.sim.models)
    finally:
        train.close()
        evaluation.close()
    cfg.eval.domain_rand = True  # asked for explicitly
    ctx = RunContext(spec=validate_config(cfg), robot=robot, motion=default_motion, run_dir=None)
    env = ctx.make_env(num_envs=2, training=False)
    try:
        assert env.events is not None and env.events.pool is not None
    finally:
        env.close()


@pytest.mark.parametrize("override,key,message", [
    ("+domain_rand.events.frictoin={}", "domain_rand.events.frictoin", "did you mean 'friction'?"),
    ("+domain_rand.events.friction.static_rnage=[0.3,1.0]", "domain_rand.events.friction", "unknown parameter 'static_rnage'"),
    ("domain_rand.events.push.lin_vel=[0.5,fast,0.2]", "domain_rand.events.push.lin_vel", "expected a list of numbers"),
    ("domain_rand.events.push.ang_vel=0.5", "domain_rand.events.push.ang_vel", "expected a list of float"),
    ("domain_rand.events.push.interval_range_s=[1,soon]", "domain_rand.events.push.interval_range_s", "two numbers"),
    ("+domain_rand.events.friction.mode=interval", "domain_rand.events.friction.mode", "startup"),
    ("domain_rand.num_variants=0", "domain_rand.num_variants", ">= 1"),
])
def test_bad_domain_rand_input_is_one_line_naming_the_key(override, key, message):
    from kfa.launch.schema import validate_config

    with pytest.raises(ConfigError) as err:
        validate_config(compose(["compute=smoke", "domain_rand=kfa_authors", override]))
    msg = str(err.value)
    assert "\n" not in msg and key in msg and message in msg, msg


@pytest.fixture(scope="module")
def dr_run(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("dr_runs") / "smoke"
    res = run_kfa(["+experiment=ablation_beyondmimic", "compute=smoke", "domain_rand=kfa_authors", "eval.video=false",
                   f"hydra.run.dir={run_dir}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    return run_dir


@pytest.mark.slow
def test_smoke_training_with_kfa_authors(dr_run):
    from omegaconf import OmegaConf

    cfg = OmegaConf.load(dr_run / "resolved_config.yaml")
    assert set(cfg.domain_rand.events) == AUTHORS_EVENTS and cfg.eval.domain_rand is False
    m = json.loads((dr_run / "metrics.json").read_text())
    assert m["num_trials"] == 2 and "push" not in m and (dr_run / "train" / "model_1.pt").is_file()


@pytest.mark.slow
def test_bad_event_parameter_stops_the_run_in_one_line_before_writing(tmp_path):
    out = tmp_path / "never"
    res = run_kfa(["+experiment=ablation_beyondmimic", "compute=smoke", "domain_rand=kfa_authors",
                   "domain_rand.events.push.lin_vel=[0.5,x,0.2]", f"hydra.run.dir={out}"], cwd=REPO)
    err = [line for line in res.stderr.splitlines() if line.strip()]
    assert res.returncode != 0 and len(err) == 1 and err[0].startswith("kfa: error: domain_rand.events.push.lin_vel"), err
    assert not out.exists()


@pytest.mark.slow
def test_kfa_eval_push_sweep_writes_the_curve(dr_run, tmp_path):

    out = tmp_path / "sweep"
    res = run_module("kfa.eval", [dr_run, "eval.push.times_s=[0.1]", "eval.push.directions_deg=[0,180]",
                                  "eval.max_frames=25", "eval.recovery_trials=0", "eval.num_trials=1", "eval.plot=false",
                                  "--push-sweep", "0,3", "--out", out], cwd=tmp_path, timeout=300)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "push sweep: 0 m/s" in res.stdout
    sweep = json.loads((out / "push_sweep.json").read_text())
    rows = sweep["per_magnitude"]
    assert [r["magnitude_mps"] for r in rows] == [0.0, 3.0] and all(r["num_trials"] == 2 for r in rows)
    assert (out / "push_sweep.png").stat().st_size > 0
    m = json.loads((out / "metrics.json").read_text())
    assert m["push"]["per_magnitude"] == rows and m["config"]["domain_rand"] is False
    assert "Push trials of rsl_ppo" in (out / "eval_table.md").read_text()
