"""Contact-phase agreement and per-body error quantiles on real MuJoCo states."""

from __future__ import annotations

import numpy as np

from conftest import exact_reset
from kfa.evaluation.config import EvalConfig
from kfa.evaluation.protocol import evaluate, format_table
from kfa.evaluation.contact import ContactBodyMeter, reference_foot_contact

LIFTED, PLANTED = 440, 300  # default motion: the right foot is up in frames 387..493 (single-leg balance)


def test_reference_contact_follows_the_lifted_foot(robot, make_env):
    env = make_env(num_envs=1, training=False)
    c = reference_foot_contact(robot, env.ref, 0.03)
    left, right = robot.cfg.feet_bodies.index("left_ankle_roll_link"), robot.cfg.feet_bodies.index("right_ankle_roll_link")
    assert c[:, left].all()  # the left foot is planted throughout
    assert not c[LIFTED, right] and c[PLANTED, right]
    assert 90 < (~c[:, right]).sum() < 130


def test_a_planted_foot_under_a_lifted_reference_disagrees(robot, make_env):
    env = make_env(num_envs=2, training=False)
    s = exact_reset(env, np.array([LIFTED, PLANTED]))  # robot 0 lifts the right foot, robot 1 stands on both
    meter = ContactBodyMeter(robot, env, force_threshold=8.0, height_threshold=0.03)
    s.time_idx = np.array([LIFTED, LIFTED])  # both trials are asked for the single-leg stance
    s.body_pos_w = s.body_pos_w.copy()
    s.body_pos_w[1, :, 0] += 0.1  # robot 1's bodies 0.1 m off their reference, robot 0's exactly on it
    meter.add(s, np.array([True, True]))
    right, left = "right_ankle_roll_link", "left_ankle_roll_link"
    assert meter.trial(0)["per_foot"] == {left: 1.0, right: 1.0}
    assert meter.trial(1)["per_foot"] == {left: 1.0, right: 0.0}
    assert meter.trial(1)["overall"] == 0.5
    contact, err = meter.summary()
    assert contact["per_foot"][right] == 0.5 and contact["robot_contact_share"][right] == 0.5
    assert contact["reference_contact_share"][right] == 0.0
    for vals in err["bodies"].values():  # samples {0, 0.1} per body: linear quantiles
        np.testing.assert_allclose(vals, [0.05, 0.09, 0.099], atol=1e-9)
    np.testing.assert_allclose(err["all_bodies"], [0.05, 0.1, 0.1], atol=1e-9)  # B zeros, then B values of 0.1
    meter.add(s, np.array([False, False]))  # nothing counted
    assert meter.summary()[0]["frames"] == 2


def test_evaluation_reports_contact_phase_and_body_error_quantiles(make_env, default_motion):
    factory = lambda n, sc: make_env([f"init_state.scale={sc}"], num_envs=n, motion=default_motion, training=False)  # noqa: E731

    def replay(env):
        return (env.state.ref_joint_pos - env.robot.default_joint_pos) / env.action_scale

    m = evaluate(factory, replay, EvalConfig(num_trials=2, max_frames=30), progress=False)
    c = m["contact_phase"]
    assert 0.0 <= c["overall"] <= 1.0 and set(c["per_foot"]) == {"left_ankle_roll_link", "right_ankle_roll_link"}
    assert c["frames"] == sum(int(round(t["tracked_s"] / 0.02)) for t in m["trials"])
    q = m["body_pos_error_m"]
    assert q["quantiles"] == [0.5, 0.9, 0.99]
    for vals in q["bodies"].values():
        assert vals == sorted(vals)
    assert all("contact_phase" in t for t in m["trials"])
    table = format_table([("replay", m)], budget="test")
    assert "| Contact |" in table and "Contact-phase agreement of replay" in table and "p50 / p90 / p99" in table
