import numpy as np
import pytest

from conftest import exact_reset
from kfa.geometry import axis_angle_to_quat, quat_mul
from kfa.registry import REGISTRY


def term(name, **params):
    p = REGISTRY.get("termination", name)
    return lambda state: p.obj(state, p.make_params(params, name))


@pytest.fixture
def state(make_env):
    return exact_reset(make_env(num_envs=3), 50)


@pytest.mark.parametrize("name", ["anchor_height_error", "anchor_gravity_error", "body_height_error", "bad_tracking"])
def test_no_termination_on_the_reference(state, name):
    assert not term(name)(state).any()


def test_anchor_height_error_threshold(state):
    state.body_pos_w = state.body_pos_w.copy()
    state.body_pos_w[:, state.anchor, 2] -= np.array([0.1, 0.26, 0.0])
    assert term("anchor_height_error", threshold=0.25)(state).tolist() == [False, True, False]


def test_anchor_gravity_error_detects_tilt_not_yaw(state):
    a = state.anchor
    q = state.body_quat_w.copy()
    q[0, a] = quat_mul(axis_angle_to_quat(np.array([0.0, 0.0, 2.0])), q[0, a])  # yaw only
    q[1, a] = quat_mul(axis_angle_to_quat(np.array([1.4, 0.0, 0.0])), q[1, a])  # fell sideways
    state.body_quat_w = q
    assert term("anchor_gravity_error", threshold=0.8)(state).tolist() == [False, True, False]


def test_body_height_error_on_an_end_effector(state):
    state.body_pos_w = state.body_pos_w.copy()
    state.body_pos_w[2, state.body_index(["right_ankle_roll_link"])[0], 2] += 0.3
    assert term("body_height_error")(state).tolist() == [False, False, True]


def test_bad_tracking_checks_anchor_position_and_bodies(state):
    state.body_pos_w = state.body_pos_w.copy()
    state.body_pos_w[0, :, 0] += 0.6  # whole robot 0.6 m away: anchor error
    state.body_pos_w[1, state.body_index(["left_wrist_yaw_link"])[0], 1] += 0.3  # hand off
    state.update_relative()
    assert term("bad_tracking")(state).tolist() == [True, True, False]


def test_patience_delays_termination(make_env):
    env = make_env(["termination.terms.bad_tracking.patience_s=0.1", "termination.terms.bad_tracking.patience_episodes=all"],
                   num_envs=2)
    exact_reset(env, 0)
    mgr = env.terminations
    s = env.state
    s.body_pos_w = s.body_pos_w.copy()
    s.body_pos_w[0, :, 0] += 1.0
    fired = [mgr.compute(s)[0] for _ in range(6)]
    assert fired == [False, False, False, False, True, True]  # 0.1 s = 5 steps of 0.02 s
