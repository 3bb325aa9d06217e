"""The balance and recovery reward plugins of the paper's full table (method.md §5) on real env
states (reset exactly onto the reference, then perturbed, against hand-computed numbers), and the
three reward sets that use them (kfa_paper, kfa_authors_969, kfa_authors_0203)."""

import dataclasses
import importlib

import numpy as np
import pytest
from omegaconf import OmegaConf

from conftest import compose, exact_reset, reward_term
from kfa.env.terms import RewardManager, build_terms
from kfa.errors import ConfigError
from kfa.geometry import axis_angle_to_quat, quat_apply, quat_mul
from kfa.registry import REGISTRY

NEW_TERMS = ["motion_center_of_mass", "motion_close_feet", "penalty_relative_root_orientation",
             "penalty_relative_shoulder_height", "xy_root_movement", "action_acceleration",
             "root_feet_tracking_error"]
LEFT, RIGHT = "left_ankle_roll_link", "right_ankle_roll_link"
EPS = 0.1  # recovery.stand_epsilon of the default config


term = reward_term


def gated(**entry):
    """The reward entry ``entry`` (type, gate, stand_epsilon, plugin parameters) as the term
    manager gives it with weight 1 and dt 1: state → (N,) gate masks × r."""
    cfg = OmegaConf.create({"terms": {"x": {"weight": 1.0, **entry}}})
    return lambda state: RewardManager.from_config(cfg, state.num_envs, 1.0, training=False).compute(state)


@pytest.fixture
def state(make_env):
    env = make_env(num_envs=3)
    s = exact_reset(env, 100)
    for name in ("body_pos_w", "body_quat_w", "contact_force_w", "com_w", "prev_body_pos_w"):
        setattr(s, name, getattr(s, name).copy())
    s.body_lin_vel_w = s.ref_body_lin_vel_w.copy()
    s.body_ang_vel_w = s.ref_body_ang_vel_w.copy()
    return s


def lower_shoulders(s, by):
    """Put both robot shoulders ``by`` (N,) m below the reference's and refresh shoulder_gap."""
    sh = s.body_index(s.shoulder_bodies)
    s.body_pos_w[:, sh, 2] = s.ref_body_pos_w[:, sh, 2] - np.asarray(by, dtype=float)[:, None]
    s.update_recovery()


def test_every_new_term_is_registered_with_a_documented_params_dataclass():
    for name in NEW_TERMS:
        plugin = REGISTRY.get("reward", name)
        assert dataclasses.is_dataclass(plugin.params), name
        doc = importlib.import_module(plugin.obj.__module__).__doc__
        assert doc and len(doc) > 80, name


def test_new_terms_are_zero_on_the_reference(state):
    for name in NEW_TERMS:  # no contact forces before the first physics step: CoM term is off
        np.testing.assert_allclose(term(name)(state), 0.0, atol=1e-9, err_msg=name)


# -- motion_center_of_mass ------------------------------------------------------------------------
def test_center_of_mass_over_the_lower_foot_only_on_single_foot_support(state):
    lf, rf = state.body_index([LEFT, RIGHT])
    cl, cr = state.contact_index([LEFT, RIGHT])
    state.body_pos_w[:, lf, 2] = 0.03
    state.body_pos_w[:, rf, 2] = 0.15  # the right foot is lifted: the left one is f_min
    state.com_w[:, :2] = state.body_pos_w[:, lf, :2] + np.array([0.03, 0.04])  # 0.05 m off
    f = np.zeros_like(state.contact_force_w)
    f[0, cl, 2] = 8.1  # only the left foot loaded, just above 8 N: single support
    f[1, cl, 2] = 7.9  # just below: no foot loaded
    f[2, cl, 2], f[2, cr, 2] = 100.0, 8.1  # both loaded: double support
    state.contact_force_w = f
    np.testing.assert_allclose(term("motion_center_of_mass")(state), [np.exp(-0.05 / 0.16), 0.0, 0.0], rtol=1e-9)
    np.testing.assert_allclose(term("motion_center_of_mass", squared=True)(state),
                               [np.exp(-0.0025 / 0.16), 0.0, 0.0], rtol=1e-9)
    np.testing.assert_allclose(term("motion_center_of_mass", threshold=7.0, std=0.5)(state),
                               [np.exp(-0.05 / 0.25), np.exp(-0.05 / 0.25), 0.0], rtol=1e-9)


def test_center_of_mass_picks_the_lower_foot_and_the_height_rule(state):
    lf, rf = state.body_index([LEFT, RIGHT])
    state.body_pos_w[:, lf, 2] = 0.03 + np.array([0.3, 0.051, 0.049])  # the right foot is lower
    state.body_pos_w[:, rf, 2] = 0.03
    state.com_w[:, :2] = state.body_pos_w[:, rf, :2] + np.array([0.0, 0.1])  # 0.1 m from the right foot
    # height rule: single support when the feet heights differ by more than 5 cm (no contacts needed)
    r = term("motion_center_of_mass", unbalanced="height", height_gap=0.05, squared=True, std=0.4)(state)
    np.testing.assert_allclose(r, [np.exp(-0.01 / 0.16), np.exp(-0.01 / 0.16), 0.0], rtol=1e-9)
    with pytest.raises(ConfigError, match="unbalanced"):
        term("motion_center_of_mass", unbalanced="sometimes")(state)


# -- motion_close_feet ----------------------------------------------------------------------------
def test_close_feet_penalises_the_horizontal_shortfall_below_min_distance(state):
    lf, rf = state.body_index([LEFT, RIGHT])
    state.body_pos_w[:, lf] = state.body_pos_w[:, rf]
    state.body_pos_w[0, lf, :2] += [0.06, 0.08]  # 0.10 m apart: 0.06 m too close
    state.body_pos_w[1, lf, :2] += [0.0, 0.17]  # farther than 0.16 m
    state.body_pos_w[2, lf, 2] += 0.3  # straight above the other foot: 0 m horizontally
    np.testing.assert_allclose(term("motion_close_feet")(state), [0.06, 0.0, 0.16], atol=1e-12)
    np.testing.assert_allclose(term("motion_close_feet", min_distance=0.2)(state), [0.1, 0.03, 0.2], atol=1e-12)


# -- penalty_relative_root_orientation ------------------------------------------------------------
def test_relative_root_orientation_is_the_squared_angle_to_the_reanchored_root(state):
    r = state.root
    state.body_quat_w[1, r] = quat_mul(axis_angle_to_quat(np.array([0.3, 0.0, 0.0])), state.body_quat_w[1, r])
    state.body_quat_w[2, r] = quat_mul(axis_angle_to_quat(np.array([0.0, 0.0, 0.5])), state.body_quat_w[2, r])
    np.testing.assert_allclose(term("penalty_relative_root_orientation")(state), [0.0, 0.09, 0.25], atol=1e-6)
    # the whole robot turned about z: the re-anchored reference turns with it
    yaw = axis_angle_to_quat(np.array([0.0, 0.0, 0.7]))
    state.body_quat_w[0] = quat_mul(np.broadcast_to(yaw, state.body_quat_w[0].shape), state.body_quat_w[0])
    state.update_relative()
    np.testing.assert_allclose(term("penalty_relative_root_orientation")(state)[0], 0.0, atol=1e-6)


# -- penalty_relative_shoulder_height -------------------------------------------------------------
def test_relative_shoulder_height_sums_squared_height_errors(state):
    ls, rs = state.body_index(state.shoulder_bodies)
    z = state.ref_body_pos_rel[:, :, 2]
    state.body_pos_w[:, ls, 2] = z[:, ls] - np.array([0.2, 0.1, -0.3])  # env 2: above the reference
    state.body_pos_w[:, rs, 2] = z[:, rs] - np.array([0.0, 0.1, 0.0])
    np.testing.assert_allclose(term("penalty_relative_shoulder_height")(state), [0.04, 0.02, 0.09], atol=1e-12)
    only_right = term("penalty_relative_shoulder_height", bodies=[state.shoulder_bodies[1]])(state)
    np.testing.assert_allclose(only_right, [0.0, 0.01, 0.0], atol=1e-12)


# -- xy root movement before / after stand: xy_root_movement behind the stand gates ---------------
def moved_root(state):
    """Every root moved 0.05 m horizontally (and 0.2 m up) over the last control step."""
    state.prev_body_pos_w = state.body_pos_w.copy()
    state.body_pos_w[:, state.root] += [0.03, 0.04, 0.2]


def test_xy_root_movement_before_stand_only_while_the_shoulders_are_more_than_eps_low(state):
    moved_root(state)
    lower_shoulders(state, [EPS + 1e-3, EPS - 1e-3, 0.5])
    np.testing.assert_allclose(state.shoulder_gap, [EPS + 1e-3, EPS - 1e-3, 0.5], atol=1e-9)
    np.testing.assert_allclose(term("xy_root_movement")(state), 0.05, atol=1e-12)
    before = dict(type="xy_root_movement", gate="below_reference")
    np.testing.assert_allclose(gated(**before)(state), [0.05, 0.0, 0.05], atol=1e-12)
    np.testing.assert_allclose(gated(**before, stand_epsilon=0.3)(state), [0.0, 0.0, 0.05], atol=1e-12)
    # another body: the torso did not move
    np.testing.assert_allclose(gated(**before, body="torso_link")(state), 0.0)


def test_xy_root_movement_after_stand_is_the_complement(state):
    moved_root(state)
    lower_shoulders(state, [EPS + 1e-3, EPS - 1e-3, -0.5])  # env 2: shoulders above the reference
    after = gated(type="xy_root_movement", gate="stood")(state)
    np.testing.assert_allclose(after, [0.0, 0.05, 0.05], atol=1e-12)
    before = gated(type="xy_root_movement", gate="below_reference")(state)
    np.testing.assert_allclose(before + after, 0.05, atol=1e-12)
    # the authors' ε = 0.01 m: stood = shoulders at most 1 cm below the reference (boundary included)
    state.shoulder_gap = np.array([0.01, 0.01 + 1e-6, 0.0])
    np.testing.assert_allclose(gated(type="xy_root_movement", gate="stood", stand_epsilon=0.01)(state),
                               [0.05, 0.0, 0.05], atol=1e-12)


def test_a_gate_list_opens_only_where_every_gate_is_open(state):
    moved_root(state)
    lower_shoulders(state, [0.6, 0.3, 0.6])  # τ_h 0.5: envs 0 and 2 recovering; all more than ε low
    state.recovering = np.array([True, False, True])
    both = gated(type="xy_root_movement", gate=["recovering", "below_reference"], stand_epsilon=0.55)(state)
    np.testing.assert_allclose(both, [0.05, 0.0, 0.05], atol=1e-12)
    state.shoulder_gap = np.array([0.6, 0.6, 0.5])  # env 2: recovering, but within ε = 0.55
    np.testing.assert_allclose(gated(type="xy_root_movement", gate=["recovering", "below_reference"],
                                     stand_epsilon=0.55)(state), [0.05, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(gated(type="xy_root_movement", gate=["always"])(state), 0.05, atol=1e-12)


def test_upright_is_the_complement_of_recovering(state):
    moved_root(state)
    lower_shoulders(state, [0.6, 0.3, -0.7])  # τ_h 0.5: env 1 within it; env 2 high above the reference
    assert state.recovering.tolist() == [True, False, True]
    up = gated(type="xy_root_movement", gate="upright")(state)
    down = gated(type="xy_root_movement", gate="recovering")(state)
    np.testing.assert_allclose(up, [0.0, 0.05, 0.0], atol=1e-12)
    np.testing.assert_allclose(up + down, 0.05, atol=1e-12)


def test_the_upright_reward_set_pays_tracking_only_while_1rc_is_clear(state):
    """beyondmimic_recovery_upright: beyondmimic_recovery with every motion_* term gated upright,
    and nothing else changed."""
    base = compose(["reward=beyondmimic_recovery"]).reward
    up = compose(["reward=beyondmimic_recovery_upright"]).reward
    assert set(up.terms) == set(base.terms)
    for name, entry in up.terms.items():
        moved = name.startswith("motion_")
        assert (entry.get("gate") == "upright") == moved, name
        assert {k: v for k, v in entry.items() if k != "gate"} == {k: v for k, v in base.terms[name].items() if k != "gate"}
    lower_shoulders(state, [0.9, 0.0, 0.0])  # env 0 fallen
    r_up = RewardManager.from_config(up, state.num_envs, 1.0, training=False)
    r_base = RewardManager.from_config(base, state.num_envs, 1.0, training=False)
    total_up, total_base = r_up.compute(state), r_base.compute(state)
    motion = sum(r_base.episode_sums[n] for n in base.terms if n.startswith("motion_"))
    assert motion[0] > 0  # tracking terms pay the fallen env under the paper's formulation
    np.testing.assert_allclose(total_up, total_base - motion * np.array([1.0, 0.0, 0.0]), atol=1e-9)


@pytest.mark.parametrize("entry,expected", [
    ({"gate": "standing"}, "reward.terms.x.gate: unknown gate 'standing'; expected one of ['always', 'recovering', "
                           "'upright', 'below_reference', 'stood']"),
    ({"gate": ["recovering", "stod"]}, "reward.terms.x.gate: unknown gate 'stod'"),
    ({"gate": []}, "reward.terms.x.gate: expected a gate or a list of gates"),
    ({"gate": 3}, "reward.terms.x.gate: expected a gate or a list of gates"),
    ({"stand_epsilon": 0.1}, "reward.terms.x.stand_epsilon: applies to the gates ['below_reference', 'stood']"),
    ({"gate": "recovering", "stand_epsilon": 0.1}, "reward.terms.x.stand_epsilon: applies to the gates"),
    ({"gate": "stood", "stand_epsilon": -0.1}, "reward.terms.x.stand_epsilon: must be >= 0"),
    ({"gate": "stood", "stand_epsilon": "high"}, "reward.terms.x.stand_epsilon: expected a number"),
])
def test_bad_gates_are_one_line_naming_the_key(entry, expected):
    with pytest.raises(ConfigError) as err:
        build_terms("reward", {"x": {"type": "xy_root_movement", "weight": -1.0, **entry}}, "reward.terms")
    assert str(err.value).startswith(expected) and "\n" not in str(err.value), str(err.value)


# -- action terms ---------------------------------------------------------------------------------
def test_action_rate_before_stand(state):
    knee = state.joint_names.index("left_knee_joint")
    state.prev_action = np.zeros((3, 29))
    state.action = np.zeros((3, 29))
    state.action[:, knee] = 0.5
    lower_shoulders(state, [EPS + 1e-3, EPS - 1e-3, 0.5])
    before = dict(type="action_rate", gate="below_reference")
    np.testing.assert_allclose(gated(**before)(state), [0.25, 0.0, 0.25], atol=1e-12)
    np.testing.assert_allclose(gated(**before, joints=[".*_ankle_.*_joint"])(state), 0.0)
    np.testing.assert_allclose(gated(**before, stand_epsilon=0.05)(state), 0.25)


def test_action_acceleration_is_the_second_difference(state):
    knee = state.joint_names.index("right_knee_joint")
    a, a1, a2 = (np.zeros((3, 29)) for _ in range(3))
    a[0, 0], a1[0, 0], a2[0, 0] = 1.0, 0.5, 0.0  # constant rate: no acceleration
    a[1, 0], a1[1, 0], a2[1, 0] = 1.0, 0.0, 1.0  # (1 - 0 + 1)² = 4
    a[2, knee] = 0.3
    state.action, state.prev_action, state.prev_prev_action = a, a1, a2
    np.testing.assert_allclose(term("action_acceleration")(state), [0.0, 4.0, 0.09], atol=1e-12)
    np.testing.assert_allclose(term("action_acceleration", joints=[".*_knee_joint"])(state), [0.0, 0.0, 0.09],
                               atol=1e-12)


# -- feet slip after stand: feet_slip behind the stood gate --------------------------------------
def test_feet_slip_after_stand_needs_a_loaded_foot_and_a_stood_robot(state):
    lf = state.body_index([LEFT])[0]
    c = state.contact_index([LEFT])[0]
    v = np.zeros_like(state.body_lin_vel_w)
    v[:, lf] = [0.3, 0.4, 0.7]  # 0.5 m/s horizontally
    state.body_lin_vel_w = v
    f = np.zeros_like(state.contact_force_w)
    f[:, c, 2] = [8.1, 7.9, 100.0]  # just above / just below 8 N / loaded
    state.contact_force_w = f
    lower_shoulders(state, [EPS - 1e-3, EPS - 1e-3, EPS + 1e-3])  # env 2 has not stood up
    after = dict(type="feet_slip", gate="stood")
    np.testing.assert_allclose(gated(**after)(state), [np.sqrt(0.5), 0.0, 0.0], rtol=1e-9)
    np.testing.assert_allclose(gated(**after, threshold=5.0)(state), [np.sqrt(0.5), np.sqrt(0.5), 0.0], rtol=1e-9)
    np.testing.assert_allclose(gated(**after, stand_epsilon=0.2)(state), [np.sqrt(0.5), 0.0, np.sqrt(0.5)], rtol=1e-9)
    slip = term("feet_slip")(state)
    np.testing.assert_allclose(gated(**after)(state), slip * (state.shoulder_gap <= EPS))


# -- root_feet_tracking_error ---------------------------------------------------------------------
def test_root_feet_tracking_error(state):
    lf = state.body_index([LEFT])[0]
    state.body_pos_w[0, lf] += [0.1, 0.0, 0.0]  # one foot 0.1 m off: 0.01 m²
    state.body_pos_w[1, state.root] += [0.0, 0.1, 0.0]  # the root 0.1 m off: both vectors, 0.02 m²
    yaw = np.broadcast_to(axis_angle_to_quat(np.array([0.0, 0.0, 0.7])), state.body_quat_w[2].shape)
    state.body_pos_w[2] = quat_apply(yaw, state.body_pos_w[2]) + [0.5, -0.3, 0.0]  # the whole robot turned
    state.body_quat_w[2] = quat_mul(yaw, state.body_quat_w[2])  # and slid: nothing to track
    state.update_relative()
    np.testing.assert_allclose(term("root_feet_tracking_error")(state), [0.01, 0.02, 0.0], atol=1e-9)
    np.testing.assert_allclose(term("root_feet_tracking_error", feet=[LEFT])(state), [0.01, 0.01, 0.0], atol=1e-9)


# -- the reward sets ------------------------------------------------------------------------------
RC, BEFORE, STOOD = ("recovering",), ("below_reference",), ("stood",)
SETS = {  # term: (weight, gates, stand_epsilon) that each set must carry
    "kfa_paper": {"motion_center_of_mass": (2.0, None, None), "motion_close_feet": (-1000.0, None, None),
                  "penalty_relative_root_orientation": (-1.0, None, None), "feet_slip": (-2.0, None, None),
                  "penalty_relative_shoulder_height": (-2.0, RC, None),
                  "penalty_xy_root_movement_before_stand": (-1.0, RC + BEFORE, None),
                  "penalty_action_rate_before_stand": (-2.0, RC + BEFORE, None),
                  "action_rate_ankle": (-20.0, None, None), "motion_relative_body_position": (4.0, None, None)},
    "kfa_authors_969": {"penalty_relative_root_orientation": (-0.25, None, None),
                        "action_acceleration": (-0.5, None, None),
                        "feet_slip_after_stand": (-1.0, STOOD, 0.1),
                        "penalty_xy_root_movement_after_stand": (-1.0, STOOD, 0.01),
                        "penalty_relative_shoulder_height": (-2.0, None, None),
                        "penalty_xy_root_movement_before_stand": (-1.0, BEFORE, 0.1),
                        "penalty_action_rate_before_stand": (-2.0, BEFORE, 0.1),
                        "dof_position_limits": (-100.0, None, None)},
    "kfa_authors_0203": {"penalty_relative_root_orientation": (-0.5, None, None), "feet_slip": (-0.5, None, None),
                         "root_feet_tracking_error": (-10.0, None, None), "motion_center_of_mass": (1.0, None, None),
                         "action_rate_knee": (-0.5, None, None), "action_rate_ankle": (-0.5, None, None),
                         "penalty_relative_shoulder_height": (-2.0, None, None),
                         "penalty_action_rate_before_stand": (-2.0, BEFORE, 0.1)},
}


@pytest.mark.parametrize("name", list(SETS))
def test_reward_sets_compose_build_and_give_finite_rewards(make_env, name):
    cfg = compose([f"reward={name}"])
    terms = {t.name: t for t in build_terms("reward", cfg.reward.terms, "reward.terms")}
    for key, (weight, gate, eps) in SETS[name].items():
        assert terms[key].settings["weight"] == weight, (name, key)
        assert terms[key].settings.get("gate") == gate, (name, key)
        assert terms[key].settings.get("stand_epsilon") == eps, (name, key)
    if name != "kfa_authors_969":
        assert "feet_slip_after_stand" not in terms and "action_acceleration" not in terms
    env = make_env([f"reward={name}"], num_envs=2)
    assert [t.name for t in env.rewards.terms] == list(terms)
    rng = np.random.default_rng(0)
    for _ in range(4):
        out = env.step(rng.uniform(-0.5, 0.5, size=(2, env.num_actions)))
        assert out.reward.shape == (2,) and np.isfinite(out.reward).all()
        for t in terms.values():
            r = np.asarray(t(env.state), dtype=float)
            assert r.shape == (2,) and np.isfinite(r).all(), (name, t.name)


def test_recovery_gate_of_the_paper_set_against_the_ungated_authors_set(make_env):
    """kfa_paper's r_rc act only while 1_rc (|shoulder gap| > τ_h = 1 m); the authors' sets always."""
    env = make_env(num_envs=2)
    s = exact_reset(env, 100)
    s.body_pos_w = s.body_pos_w.copy()
    lower_shoulders(s, [1.2, 0.5])  # env 0 fallen (1_rc), env 1 crouched below the reference
    assert s.recovering.tolist() == [True, False]
    fallen, crouched = -2.0 * 2 * 1.2**2, -2.0 * 2 * 0.5**2  # weight · Σ_shoulders Δz²
    for name, expect in (("kfa_paper", [fallen, 0.0]), ("kfa_authors_969", [fallen, crouched])):
        cfg = compose([f"reward={name}"])
        rm = RewardManager.from_config(OmegaConf.to_container(cfg.reward, resolve=True), 2, s.dt)
        assert np.isfinite(rm.compute(s)).all()
        np.testing.assert_allclose(rm.episode_sums["penalty_relative_shoulder_height"], np.array(expect) * s.dt,
                                   rtol=1e-9, err_msg=name)


def test_a_reward_set_naming_an_unknown_term_fails_with_one_line():
    cfg = compose(["reward=kfa_authors_969", "+reward.terms.no_such_term={weight:1.0}"])
    with pytest.raises(ConfigError) as err:
        build_terms("reward", cfg.reward.terms, "reward.terms")
    msg = str(err.value)
    assert "reward.terms.no_such_term" in msg and "\n" not in msg
    cfg = compose(["reward=kfa_paper", "+reward.terms.motion_center_of_mass.sigma=0.4"])
    with pytest.raises(ConfigError, match=r"reward\.terms\.motion_center_of_mass.*'sigma'") as err:
        build_terms("reward", cfg.reward.terms, "reward.terms")
    assert "\n" not in str(err.value)
