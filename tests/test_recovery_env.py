"""The recovery task in the env (method.md §2, §6): episode-start mixing, the shoulder-gap
indicator 1_rc, reward gates, patience only in recovery episodes, and their logs."""

import json

import mujoco
import numpy as np
import pytest
from conftest import compose, exact_reset, run_kfa

from kfa.env.assist import AssistParams, AssistSchedule
from kfa.env.terms import RewardManager, TerminationManager
from kfa.errors import ConfigError

# a fallen source that needs no GRSI file: the reference start itself, marked as a recovery episode
REF_AS_FALLEN = "recovery.fallen={name:reference,scale:0.0}"


def test_episodes_start_fallen_with_probability_one_minus_p(make_env):
    env = make_env(["recovery.p_reference=0.25", REF_AS_FALLEN], num_envs=200)
    shares = []
    for _ in range(5):
        env.reset()
        shares.append(env.state.recovery_episode.mean())
    assert abs(np.mean(shares) - 0.75) < 0.05


def test_tracking_only_has_no_recovery_episodes(make_env):
    env = make_env(num_envs=4)
    assert env.fallen is None and not env.state.recovery_episode.any()


@pytest.mark.parametrize("override,expected", [
    ("recovery.p_reference=1.5", "recovery.p_reference: must be in [0, 1], got 1.5"),
    ("recovery.p_reference=-0.1", "recovery.p_reference: must be in [0, 1]"),
    ("recovery.p_reference=0.5", "recovery.fallen: an init_state source for fallen starts"),
    ("recovery.shoulder_threshold=-1", "recovery.shoulder_threshold: must be >= 0"),
    ("recovery.stand_epsilon=-0.1", "recovery.stand_epsilon: must be >= 0"),
    ("+reward.terms.action_rate.gate=sometimes", "reward.terms.action_rate.gate: unknown gate 'sometimes'; expected one of ['always', 'recovering', 'upright', 'below_reference', 'stood']"),
    ("termination.terms.bad_tracking.patience_episodes=some", "termination.terms.bad_tracking.patience_episodes: unknown patience_episodes 'some'"),
    ("+termination.terms.bad_tracking.episodes=fallen", "termination.terms.bad_tracking.episodes: unknown episodes 'fallen'"),
    ("termination.terms.bad_tracking.patience_s=-3", "termination.terms.bad_tracking.patience_s: must be >= 0"),
    ("reward.terms.action_rate.weight=true", "reward.terms.action_rate.weight: expected a number, got True"),
])
def test_bad_recovery_settings_are_one_line_errors(override, expected):
    from kfa.launch.schema import validate_config

    with pytest.raises(ConfigError) as exc:
        validate_config(compose(["+experiment=ablation_beyondmimic", "termination=kfa_paper", override]))
    assert expected in str(exc.value) and "\n" not in str(exc.value)


def test_shoulder_gap_and_the_recovery_indicator(make_env):
    env = make_env(num_envs=3)
    s = exact_reset(env, 100)
    np.testing.assert_allclose(s.shoulder_gap, 0.0, atol=1e-9)
    assert not s.recovering.any()
    sh = s.body_index(s.shoulder_bodies)
    s.body_pos_w = s.body_pos_w.copy()
    s.body_pos_w[1][sh, 2] -= 1.05  # lying: shoulders 1.05 m below the reference
    s.body_pos_w[2][sh, 2] -= 0.4  # kneeling
    s.update_recovery()
    np.testing.assert_allclose(s.shoulder_gap, [0.0, 1.05, 0.4], atol=1e-9)
    assert s.recovering.tolist() == [False, True, False]  # τ_h = 0.5
    np.testing.assert_array_equal(s.gate("below_reference"), [0.0, 1.0, 1.0])  # ε = 0.1
    np.testing.assert_array_equal(s.gate("recovering"), [0.0, 1.0, 0.0])


def test_a_gated_reward_counts_only_where_its_gate_is_open(make_env):
    env = make_env(num_envs=3)
    s = exact_reset(env, 100)
    s.action = np.ones_like(s.action)  # action rate = 29 in every env
    s.recovering = np.array([False, True, False])
    s.shoulder_gap = np.array([0.0, 1.2, 0.05])
    cfg = {"terms": {"a": {"type": "action_rate", "weight": -1.0, "gate": "recovering"},
                     "b": {"type": "action_rate", "weight": -1.0, "gate": "below_reference"},
                     "c": {"type": "action_rate", "weight": -1.0}}}
    rm = RewardManager.from_config(cfg, 3, env.dt)
    total = rm.compute(s)
    np.testing.assert_allclose(rm.episode_sums["a"], [0.0, -29 * env.dt, 0.0])
    np.testing.assert_allclose(rm.episode_sums["b"], [0.0, -29 * env.dt, 0.0])  # 0.05 m is not below ε
    np.testing.assert_allclose(rm.episode_sums["c"], -29 * env.dt)
    np.testing.assert_allclose(total, [-29 * env.dt, -87 * env.dt, -29 * env.dt])


def anchor_1m_low(s):
    """The state with every env's anchor 1 m below the reference (bad tracking, low height)."""
    s.body_pos_w = s.body_pos_w.copy()
    s.body_pos_w[:, s.anchor, 2] -= 1.0
    return s


def first_firing(tm, s, steps: int) -> list:
    """Per env, the first of ``steps`` control steps at which ``tm`` ends the episode (None: never)."""
    first = [None] * s.num_envs
    for k in range(1, steps + 1):
        done = tm.compute(s)
        for i in range(s.num_envs):
            if done[i] and first[i] is None:
                first[i] = k
    return first


@pytest.mark.parametrize("episodes,fires_at", [("recovery", [3, 1]), ("all", [3, 3])])
def test_patience_applies_to_recovery_episodes_only(make_env, episodes, fires_at):
    env = make_env(num_envs=2)
    s = exact_reset(env, 100)
    s.recovery_episode = np.array([True, False])
    cfg = {"terms": {"bad_tracking": {"patience_s": 3 * env.dt, "patience_episodes": episodes}}}
    tm = TerminationManager.from_config(cfg, 2, env.dt)
    assert first_firing(tm, anchor_1m_low(s), 5) == fires_at


@pytest.mark.parametrize("episodes,fires_at", [("tracking", [None, 1]), ("recovery", [1, None]), ("all", [1, 1])])
def test_a_termination_can_end_one_kind_of_episode_only(make_env, episodes, fires_at):
    """``episodes: tracking`` (``recovery``): the term ends only episodes that started from the
    reference (fallen); the other kind goes on however long its condition holds."""
    env = make_env(num_envs=2)
    s = exact_reset(env, 100)
    s.recovery_episode = np.array([True, False])
    tm = TerminationManager.from_config({"terms": {"anchor_height_error": {"threshold": 0.25, "episodes": episodes}}}, 2, env.dt)
    assert first_firing(tm, anchor_1m_low(s), 5) == fires_at


def test_beyondmimic_recovery_ends_tracking_on_height_and_recovery_after_its_patience(make_env):
    """termination=beyondmimic_recovery: a tracking episode whose anchor is 1 m low ends at once
    (BeyondMimic's z test); a fallen start with the same error ends only after τ_bad = 3 s."""
    env = make_env(["termination=beyondmimic_recovery"], num_envs=2)
    s = exact_reset(env, 100)
    s.recovery_episode = np.array([True, False])
    env.terminations.reset(np.arange(2))
    assert first_firing(env.terminations, anchor_1m_low(s), 199) == [round(3.0 / env.dt), 1]


def test_termination_shares_are_logged_by_episode_kind(make_env):
    env = make_env(["+experiment=ablation_beyondmimic", "termination=kfa_paper", "recovery.p_reference=0.5",
                    REF_AS_FALLEN, "termination.terms.bad_tracking.patience_s=0.2"], num_envs=16)
    rng = np.random.default_rng(0)
    keys = set()
    for _ in range(150):
        res = env.step(rng.uniform(-1.5, 1.5, size=(16, env.num_actions)))
        keys |= set(res.info.get("log", {}))
    assert {"Episode_Termination/bad_tracking/recovery", "Episode_Termination/bad_tracking/tracking",
            "Episode/recovery_share", "Recovery/rc_step_share"} <= keys


def test_com_sensor_is_the_whole_robot_centre_of_mass(make_env):
    env = make_env(num_envs=2)
    env.step(np.zeros((2, env.num_actions)))
    d = mujoco.MjData(env.sim.model)
    mujoco.mj_setState(env.sim.model, d, env.sim.state[0], mujoco.mjtState.mjSTATE_FULLPHYSICS)
    mujoco.mj_forward(env.sim.model, d)
    m = env.sim.model
    com = (m.body_mass[:, None] * d.xipos).sum(axis=0) / m.body_mass.sum()
    # sensors describe the start of the last physics substep (kfa.env.sim): within one substep of motion
    assert np.linalg.norm(env.state.com_w[0] - com) < 5e-3


def test_previous_step_quantities(make_env):
    env = make_env(num_envs=2)
    s = exact_reset(env, 100)
    np.testing.assert_array_equal(s.prev_body_pos_w, s.body_pos_w)
    before, a1 = s.body_pos_w.copy(), np.full((2, env.num_actions), 0.1)
    env.step(a1)
    np.testing.assert_array_equal(env.state.prev_body_pos_w, before)
    env.step(2 * a1)
    env.step(3 * a1)
    np.testing.assert_array_equal(env.state.prev_prev_action, a1)
    np.testing.assert_array_equal(env.state.prev_action, 2 * a1)
    np.testing.assert_array_equal(env.state.action, 3 * a1)


def test_p_reference_adapts_towards_the_target_tracking_step_share(make_env):
    """A target share of env-steps in tracking episodes: p rises while fallen episodes hold most
    steps, stays in its bounds, and the fixed-p default never moves."""
    over = ["recovery=grsi", "recovery.fallen.num_states=4", "recovery.fallen.seed=7"]
    env = make_env([*over, "recovery.tracking_step_share=0.8", "recovery.p_reference_max=0.9"], num_envs=8)
    fixed = make_env(over, num_envs=8)
    ps, logged = [], []
    for _ in range(60):
        share = 1.0 - float(np.mean(env.state.recovery_episode))
        p = env.start_mix.p
        res = env.step(np.zeros((8, 29)))
        fixed.step(np.zeros((8, 29)))
        assert env.start_mix.p == pytest.approx(min(0.9, max(0.05, p + 0.01 * (0.8 - share))))
        ps.append(env.start_mix.p)
        if "log" in res.info:
            logged.append(res.info["log"]["Recovery/p_reference"])
    assert ps[-1] > 0.5 and max(ps) <= 0.9 and logged and logged[-1] > 0.5
    assert fixed.start_mix.p == 0.5 and not fixed.start_mix.adaptive


def test_evaluation_envs_keep_the_configured_p_reference(make_env):
    env = make_env(["recovery=grsi", "recovery.fallen.num_states=4", "recovery.fallen.seed=7",
                    "recovery.tracking_step_share=0.8"], num_envs=2, training=False)
    env.step(np.zeros((2, 29)))
    assert not env.start_mix.adaptive and env.start_mix.p == 0.5


def test_fallen_starts_wait_the_configured_training_steps_then_follow_p_reference(make_env):
    """recovery.fallen_starts_after_steps=N: in training, no episode starts fallen during the first N
    control steps (p = 1, logged so), afterwards the configured p applies; evaluation envs ignore it."""
    over = ["recovery=grsi", "recovery.fallen.num_states=4", "recovery.fallen.seed=7", "recovery.p_reference=0.2",
            "recovery.fallen_starts_after_steps=30", "env.episode_length_s=0.1"]  # 5-step episodes: many starts
    env = make_env(over, num_envs=8)
    early, late, logged = [], [], []
    for k in range(60):
        res = env.step(np.zeros((8, 29)))
        (early if k < 29 else late).append(bool(np.any(env.state.recovery_episode)))
        if "log" in res.info and k < 29:
            logged.append(res.info["log"]["Recovery/p_reference"])
    assert not any(early) and any(late) and logged and set(logged) == {1.0}
    assert env.start_mix.p == 0.2
    evaluation = make_env(over, num_envs=8, training=False)
    assert evaluation.start_mix.p == 0.2 and not evaluation.start_mix.counting


def test_a_resumed_run_keeps_its_clocks(make_env, tmp_path):
    """resume_clocks: the fallen-start delay, the reward ramps and a linear assist continue from the
    steps already taken; and a resumed PPO run calls it (its first iterations log p < 1 once the
    delay has passed before the checkpoint, where a restarted clock would log p = 1 again)."""
    over = ["recovery=grsi", "recovery.fallen.num_states=4", "recovery.fallen.seed=7", "recovery.p_reference=0.2",
            "recovery.fallen_starts_after_steps=30", "+reward.terms.action_rate.ramp_steps=200"]
    env = make_env(over, num_envs=4)
    assert env.start_mix.p == 1.0 and env.rewards.steps == 0
    env.resume_clocks(50)
    assert env.start_mix.p == 0.2 and not env.start_mix.counting
    assert env.rewards.steps == 50
    schedule = AssistSchedule(AssistParams(schedule="linear", anneal_steps=100))
    schedule.resume(50)
    assert schedule.scale == pytest.approx(0.5) and schedule.steps == 50
    term = next(t for t in env.rewards.terms if t.name == "action_rate")
    assert env.rewards.weight(term) == pytest.approx(term.settings["weight"] * 0.25)

    out = tmp_path / "run"
    args = ["+experiment=ablation_recover", "compute=smoke", "compute.iterations=2", "eval.recovery_trials=0",
            "recovery.fallen_starts_after_steps=48", f"hydra.run.dir={out}"]  # 2 iterations of 24 steps
    first = run_kfa(args, cwd=tmp_path)
    assert first.returncode == 0, first.stderr[-2000:]
    again = run_kfa([*args[:2], "compute.iterations=4", *args[3:-1], f"resume={out}", f"hydra.run.dir={tmp_path / 'r'}"],
                    cwd=tmp_path)
    assert again.returncode == 0, again.stderr[-2000:]
    rows = [json.loads(line) for line in (tmp_path / "r" / "train" / "metrics.jsonl").read_text().splitlines()]
    resumed = [r["Recovery/p_reference"] for r in rows if r.get("iteration", 0) >= 2 and "Recovery/p_reference" in r]
    assert resumed and all(p < 1.0 for p in resumed)
