"""The ablation rows end to end (compute=smoke) and the recovery trials of the evaluation."""

import json

import numpy as np
import pytest

from conftest import REPO, compose, run_kfa, shared_motion

ROWS = ["ablation_recover", "ablation_feet_slip_w3", "ablation_feet_slip_w5", "kfa"]


@pytest.mark.slow
def test_every_ablation_row_runs_under_smoke(tmp_path):
    """One multirun over the four new rows (one process, Hydra's basic launcher)."""
    sweep = tmp_path / "sweep"
    res = run_kfa(["-m", f"+experiment={','.join(ROWS)}", "compute=smoke", "eval.video=false",
                   f"hydra.sweep.dir={sweep}", "hydra.sweep.subdir=${run_name}"], cwd=REPO, timeout=900)
    assert res.returncode == 0, res.stderr[-3000:]
    for row in ROWS:
        m = json.loads((sweep / row / "metrics.json").read_text())
        assert m["run_name"] == row
        rec = m["recovery"]
        assert rec["num_trials"] == 2 and len(rec["trials"]) == 2 and 0 <= rec["share"] <= 1
        assert {"recovered", "time_s", "source", "start_torso_height_m"} <= set(rec["trials"][0])
        assert "Recovery trials of rsl_ppo" in (sweep / row / "eval_table.md").read_text()
        cfg = (sweep / row / "resolved_config.yaml").read_text()
        assert "p_reference: 0.5" in cfg and "name: grsi" in cfg
        logged = {k for line in (sweep / row / "train" / "metrics.jsonl").read_text().splitlines()
                  for k in json.loads(line)}
        assert "Episode_Reward/penalty_relative_shoulder_height" in logged
        # 48 smoke steps end tracking episodes only (recovery episodes have 3 s of patience)
        assert {"Episode_Termination/bad_tracking/tracking", "Recovery/rc_step_share"} <= logged
    snap = json.loads((sweep / "kfa" / "sampler.json").read_text())
    assert snap["sampler"] == "low_kinetic_energy" and len(snap["frames"]) == len(snap["weights"]) >= 2
    assert (sweep / "kfa" / "sampler_weights.png").stat().st_size > 1000
    feet = json.loads((sweep / "ablation_feet_slip_w5" / "metrics.json").read_text())
    assert feet["run_name"] == "ablation_feet_slip_w5"
    assert "weight: -5.0" in (sweep / "ablation_feet_slip_w5" / "resolved_config.yaml").read_text()


def test_each_row_changes_only_what_the_paper_changes():
    rows = {name: compose([f"+experiment={name}"]) for name in ["ablation_beyondmimic", *ROWS]}
    base, rec = rows["ablation_beyondmimic"], rows["ablation_recover"]
    assert base.recovery.p_reference == 1.0 and rec.recovery.p_reference == 0.5
    assert set(rec.reward.terms) - set(base.reward.terms) == {
        "penalty_relative_shoulder_height", "penalty_xy_root_movement_before_stand", "penalty_action_rate_before_stand"}
    assert rec.sampler == base.sampler and rec.algo == base.algo
    assert base.env.end_of_motion == "restart" and rec.env.end_of_motion == "timeout"  # the authors' end of motion
    assert {**rec.env, "end_of_motion": "restart"} == dict(base.env)
    for w, row in ((-3.0, "ablation_feet_slip_w3"), (-5.0, "ablation_feet_slip_w5")):
        cfg = rows[row]
        assert set(cfg.reward.terms) - set(rec.reward.terms) == {"feet_slip"}
        assert cfg.reward.terms.feet_slip.weight == w and cfg.reward.terms.feet_slip.threshold == 8.0
        assert cfg.termination == rec.termination and cfg.recovery == rec.recovery and cfg.sampler == rec.sampler
    full = rows["kfa"]
    assert full.sampler.name == "low_kinetic_energy" and full.recovery == rec.recovery
    assert full.termination == rec.termination and full.env == rec.env
    assert {"motion_center_of_mass", "motion_close_feet", "penalty_relative_root_orientation",
            "penalty_relative_shoulder_height"} <= set(full.reward.terms)


@pytest.mark.slow
@pytest.mark.parametrize("override,expected", [
    ("recovery.fallen.path=/nonexistent/states.npz", "/nonexistent/states.npz"),
    ("eval.recovery_seed=0", "eval.recovery_seed: 0 is the training GRSI seed"),
    ("recovery.p_reference=2", "recovery.p_reference: must be in [0, 1], got 2"),
    ("+recovery.fallen.generate.timeout=-1", "recovery.fallen.generate.timeout: must be > 0"),
    ("sampler.w_min=20", "sampler.w_min: must be <= w_max"),
    ("termination.terms.bad_tracking.patience_s=-1", "termination.terms.bad_tracking.patience_s: must be >= 0"),
    ("+reward.terms.feet_slip.gate=never", "reward.terms.feet_slip.gate: unknown gate 'never'"),
    ("+reward.terms.no_such_term={weight:1.0}", "unknown reward 'no_such_term' (reward.terms.no_such_term)"),
])
def test_bad_recovery_input_is_one_line_and_leaves_nothing(tmp_path, override, expected):
    out = tmp_path / "bad"
    res = run_kfa(["+experiment=kfa", "compute=smoke", override, f"hydra.run.dir={out}"], cwd=REPO)
    err = [line for line in res.stderr.splitlines() if line.strip() and not line.startswith("kfa.grsi: first use")]
    assert res.returncode == 2 and len(err) == 1 and expected in err[0] and err[0].startswith("kfa: error:"), res.stderr
    assert not out.exists()


def test_a_foreign_grsi_file_is_refused(make_env, tmp_path):
    from kfa.errors import KfaError
    from kfa.motion.default_motion import SHIPPED

    with pytest.raises(KfaError, match="not a GRSI state file"):
        make_env(["recovery=grsi", f"recovery.fallen.path={SHIPPED}"], num_envs=2)


def _policy_replay(env):
    return env.state.ref_joint_pos - env.robot.default_joint_pos  # PD targets on the reference (scale 1)


def _eval_cfg(**kw):
    from kfa.evaluation.config import EvalConfig

    return EvalConfig(**kw)


def test_recovery_trials_on_real_physics(make_env, robot):
    """A robot started on the standing reference counts as recovered at the first step; a fallen
    one held by PD on the reference stays down."""
    from kfa.evaluation.recovery import evaluate_recovery

    env = make_env(num_envs=1)
    standing = env.ref.qpos(robot)[0].copy()
    standing[:2] = 0.0  # evaluation places xy on the reference root
    from kfa.grsi import GrsiParams, ensure_states, load_states

    fallen = load_states(ensure_states(robot, GrsiParams(num_states=4, seed=7), progress=False), robot).qpos[:1]
    qpos = np.stack([standing, fallen[0]])
    res = evaluate_recovery(lambda n: make_env(num_envs=n, training=False), _policy_replay,
                            _eval_cfg(recovery_time_s=2.0, recovery_hold_s=0.5), qpos, np.array([0, 0]), progress=False)
    t = res["trials"]
    assert t[0]["recovered"] and t[0]["time_s"] == pytest.approx(0.02)
    assert t[0]["stood"] and t[0]["stood_s"] == pytest.approx(0.02)
    assert not t[1]["recovered"] and t[1]["time_s"] is None and t[1]["final_shoulder_gap_m"] > 0.5
    assert not t[1]["stood"] and t[1]["stood_s"] is None and res["stood"] == 1
    assert res["recovered"] == 1 and res["share"] == 0.5 and res["median_time_s"] == pytest.approx(0.02)
    assert res["_video_qpos"].shape == (101, robot.model.nq)
    tau_h = env.state.shoulder_threshold
    assert abs(t[0]["min_shoulder_gap_m"]) < 0.1 < tau_h < t[1]["min_shoulder_gap_m"] <= t[1]["final_shoulder_gap_m"]
    assert res["reached_tau_h"] == 1  # the standing start; the fallen one never rose within tau_h
    assert res["median_min_shoulder_gap_m"] == pytest.approx((t[0]["min_shoulder_gap_m"] + t[1]["min_shoulder_gap_m"]) / 2)


@pytest.mark.slow
def test_released_policy_gets_up_from_held_out_states(tmp_path):
    policy = shared_motion("../policies/kfa969_single_leg_stance.onnx")
    out = tmp_path / "onnx"
    res = run_kfa(["+experiment=eval_onnx_policy", f"algo.path={policy}", "compute=smoke", "eval.num_trials=1",
                   "eval.recovery_trials=4", "eval.recovery_time_s=4.0", "eval.video=false", f"hydra.run.dir={out}"],
                  cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    rec = json.loads((out / "metrics.json").read_text())["recovery"]
    assert rec["num_trials"] == 4 and rec["recovered"] >= 1  # measured: 10 of 16 at compute=cpu
