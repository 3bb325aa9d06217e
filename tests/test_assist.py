"""assist=hoist (kfa.env.assist): an upward force on recovery episodes while 1_rc, annealed to zero,
in training environments only."""

from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import REPO, compose, run_kfa
from kfa.env.assist import AssistParams, AssistSchedule
from kfa.geometry import axis_angle_to_quat

RECOVER = ["+experiment=ablation_beyondmimic", "compute=smoke", "termination=kfa_paper", "recovery.p_reference=0.5",
           "recovery.fallen={name:reference,scale:0.0}", "assist=hoist"]


def make_env(robot, default_motion, overrides, num_envs=4, training=True):
    from kfa.env.tracking_env import TrackingEnv, env_config

    cfg = compose([*RECOVER, *overrides])
    return TrackingEnv.from_config(robot, default_motion, env_config(cfg.env, num_envs=num_envs, num_threads=1), cfg.reward,
                                   cfg.termination, cfg.observation, cfg.sampler, cfg.init_state, training=training,
                                   recovery=cfg.recovery, assist=cfg.assist)


def lying(robot, n):
    """(n, nq) qpos of the default pose lying on its back, pelvis 0.15 m up, and zero qvel."""
    q = np.tile(robot.default_qpos(), (n, 1))
    q[:, 2] = 0.15
    q[:, 3:7] = axis_angle_to_quat(np.array([0.0, -np.pi / 2, 0.0]))
    return q, np.zeros((n, robot.model.nv))


def test_the_force_pushes_recovery_episodes_while_fallen_and_nothing_else(robot, default_motion):
    """Envs 0, 1: fallen starts lying (1_rc); env 2 lies too but is a tracking episode; env 3 tracks
    standing. Only 0 and 1 get the force (on pelvis and torso, straight up), and they rise while
    env 2, lying the same way without it, does not."""
    env = make_env(robot, default_motion, ["assist.weight_fraction=1.5", "assist.anneal_steps=1000"])
    try:
        env.reset(np.arange(3), states=lying(robot, 3))
        env.state.recovery_episode[2] = False
        assert env.state.recovering[:3].all() and not env.state.recovering[3]
        pelvis = env.state.body_index(["pelvis"])[0]
        z0 = env.state.body_pos_w[:, pelvis, 2].copy()
        for _ in range(10):
            env.advance(np.zeros((4, env.num_actions)))
        xf = env.sim._xfrc[:, 0, env.sim.model.nu:].reshape(4, -1, 6)
        ids = env.assist.body_ids
        weight = float(env.sim.model.body_mass.sum()) * 9.81
        np.testing.assert_allclose(xf[:2][:, ids, 2].sum(axis=1), 1.5 * weight * (1 - 9 / 1000), rtol=1e-9)
        assert not np.delete(xf[:2], ids, axis=1).any() and not xf[:2][:, :, [0, 1, 3, 4, 5]].any()
        assert not xf[2:].any()
        rise = env.state.body_pos_w[:, pelvis, 2] - z0
        assert rise[0] > 0.1 and rise[1] > 0.1 and rise[2] < 0.05, rise
    finally:
        env.close()


def test_the_linear_schedule_reaches_zero_and_then_pushes_nothing(robot, default_motion):
    env = make_env(robot, default_motion, ["assist.anneal_steps=5"], num_envs=2)
    try:
        env.reset(np.arange(2), states=lying(robot, 2))
        scales = []
        for _ in range(7):
            env.advance(np.zeros((2, env.num_actions)))
            scales.append(env.assist.schedule.scale)
        np.testing.assert_allclose(scales, [0.8, 0.6, 0.4, 0.2, 0.0, 0.0, 0.0], atol=1e-12)
        assert not env.sim._xfrc.any() or not env.sim._xfrc[:, :, env.sim.model.nu:].any()
    finally:
        env.close()


def test_the_linear_schedule_waits_for_the_first_fallen_starts(robot, default_motion):
    """With recovery.fallen_starts_after_steps = 3 the force stays full for 3 control steps (no
    recovery episodes to push yet), then anneals over anneal_steps, as without a delay."""
    env = make_env(robot, default_motion, ["assist.anneal_steps=4", "recovery.fallen_starts_after_steps=3"], num_envs=2)
    try:
        scales = []
        for _ in range(8):
            env.advance(np.zeros((2, env.num_actions)))
            scales.append(env.assist.schedule.scale)
        np.testing.assert_allclose(scales, [1.0, 1.0, 1.0, 0.75, 0.5, 0.25, 0.0, 0.0], atol=1e-12)
        env.resume_clocks(4)  # a resumed run: one step into the anneal
        assert env.assist.schedule.scale == 0.75
    finally:
        env.close()


def test_the_adaptive_schedule_decays_only_when_enough_fallen_starts_stand():
    s = AssistSchedule(AssistParams(schedule="adaptive", window_episodes=4, stand_rate=0.5, decay=0.5, min_scale=0.2))
    s.episodes_ended(np.array([True, False, False, False]))  # 1 of 4 stood: no decay
    assert s.scale == 1.0 and s.stand_rate == 0.25
    s.episodes_ended(np.array([True, True, True]))
    s.episodes_ended(np.array([False]))  # 3 of 4: decays
    assert s.scale == 0.5 and s.stand_rate == 0.75
    s.episodes_ended(np.ones(4, dtype=bool))  # 0.25 ≥ min_scale 0.2
    assert s.scale == 0.25
    s.episodes_ended(np.ones(4, dtype=bool))  # 0.125 < 0.2: off
    assert s.scale == 0.0
    for _ in range(100):
        s.step()
    assert s.scale == 0.0


def test_evaluation_environments_have_no_assist(robot, default_motion):
    env = make_env(robot, default_motion, [], num_envs=2, training=False)
    try:
        assert env.assist is None
        env.reset(np.arange(2), states=lying(robot, 2))
        env.advance(np.zeros((2, env.num_actions)))
        assert env.sim._xfrc is None
    finally:
        env.close()


@pytest.mark.parametrize("override,expected", [
    ("assist.schedule=sometimes", "assist.schedule: expected one of ['linear', 'adaptive'], got 'sometimes'"),
    ("assist.weight_fraction=-1", "assist.weight_fraction: must be >= 0"),
    ("+assist.bodys=[pelvis]", "assist: unknown parameter 'bodys' (did you mean 'bodies'?)"),
])
def test_bad_assist_settings_are_one_line_errors(override, expected):
    from kfa.errors import ConfigError
    from kfa.launch.schema import validate_config

    with pytest.raises(ConfigError) as exc:
        validate_config(compose([*RECOVER, override]))
    assert str(exc.value).startswith(expected) and "\n" not in str(exc.value)


def test_assist_without_recovery_episodes_is_refused_in_one_line(tmp_path):
    res = run_kfa(["+experiment=ablation_beyondmimic", "compute=smoke", "assist=hoist"], cwd=tmp_path)
    assert res.returncode == 2 and res.stderr.strip().splitlines()[-1].startswith(
        "kfa: error: assist: it pushes recovery episodes only"), res.stderr
    assert not (tmp_path / "outputs").exists()


def test_a_run_logs_the_assist_and_records_that_training_used_it(tmp_path):
    run_dir = tmp_path / "run"
    res = run_kfa(["+experiment=ablation_recover", "compute=smoke", "assist=hoist", "assist.anneal_steps=24",
                   "eval.recovery_trials=0", f"hydra.run.dir={run_dir}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    metrics = json.loads((run_dir / "metrics.json").read_text())
    rec = metrics["assist"]
    assert rec["name"] == "hoist" and rec["in_evaluation"] is False and rec["final_scale"] == 0.0
    assert rec["training_control_steps"] >= 24 and rec["bodies"] == ["pelvis", "torso_link"]
    rows = [json.loads(line) for line in (run_dir / "train" / "metrics.jsonl").read_text().splitlines()]
    scales = [r["Assist/scale"] for r in rows if "Assist/scale" in r]
    assert scales and scales[-1] == 0.0 and max(scales) > 0.0
