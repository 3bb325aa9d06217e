"""GRSI states are gravity-settled (issue 21): every stored state stays put when released under
zero torque, standing drops from varying heights produce states, and generation reports the
settled share and what it dropped. Small sets only (8 to 16 states)."""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest

from kfa.errors import ConfigError
from kfa.geometry import quat_to_mat
from kfa.grsi import GrsiParams, generate_file, load_states, params_from_config
from kfa.grsi.model import with_floor_friction, zero_torque_model

# The rest check the stored states must pass: released at rest under zero torque on their floor
# friction, after REST_S s no joint has moved more than JOINT_TOL rad and no body origin more than
# BODY_TOL m (GrsiParams' rest_check_time, rest_joint_tol and rest_body_tol defaults).
REST_S, JOINT_TOL, BODY_TOL = 0.5, 0.1, 0.02
MIXED = GrsiParams(num_states=16, seed=11, drop_fraction=0.5)  # 8 drops, the rest recombined


@pytest.fixture(scope="module")
def mixed(robot, tmp_path_factory):
    path = tmp_path_factory.mktemp("grsi_settled") / "mixed.npz"
    res = generate_file(robot, MIXED, path, progress=False)
    return load_states(path, robot), res


def released_motion(robot, qpos: np.ndarray, friction: np.ndarray, seconds: float) -> np.ndarray:
    """(N, 2): largest joint (rad) and body-origin (m) displacement of each pose released at rest
    under zero torque on its floor friction, after ``seconds`` of plain ``mj_step``."""
    base = zero_torque_model(robot)
    out = np.zeros((len(qpos), 2))
    for k, (q, mu) in enumerate(zip(qpos, friction)):
        m = with_floor_friction(base, robot.cfg.floor_geom, float(mu))
        d = mujoco.MjData(m)
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        x0 = d.xpos.copy()
        for _ in range(int(round(seconds / m.opt.timestep))):
            mujoco.mj_step(m, d)
        out[k] = (np.abs(d.qpos[robot.qpos_adr] - q[robot.qpos_adr]).max(), np.linalg.norm(d.xpos - x0, axis=1).max())
    return out


def test_rest_tolerances_of_these_tests_are_the_defaults():
    p = GrsiParams()
    assert (p.rest_check_time, p.rest_joint_tol, p.rest_body_tol) == (REST_S, JOINT_TOL, BODY_TOL)


def test_no_stored_state_moves_when_released_under_zero_torque(robot, mixed):
    states, _ = mixed
    assert {0, 1} <= set(states.source.tolist())  # drops and recombined states both checked
    moved = released_motion(robot, states.qpos, states.extra["friction"], REST_S)
    worst = moved.max(axis=0)
    assert worst[0] <= JOINT_TOL and worst[1] <= BODY_TOL, \
        f"stored states move under zero torque: joint {worst[0]:.3f} rad, body {worst[1]:.3f} m in {REST_S} s"
    # the generator's own rest check saw the same motion (rollout chunks vs plain stepping)
    np.testing.assert_allclose(states.extra["rest_motion"], moved, atol=2e-3)
    speed = states.extra["final_speed"]  # every state, recombined ones too, met the settling criterion
    assert (speed[:, 0] < MIXED.joint_speed_tol).all() and (speed[:, 1] < MIXED.root_lin_speed_tol).all()
    assert (speed[:, 2] < MIXED.root_ang_speed_tol).all() and (states.extra["settle_time"] >= MIXED.hold_time).all()


def test_counts_add_up_and_every_simulated_state_is_stored_surplus_or_dropped(mixed):
    from kfa.grsi.info import settle_report

    states, res = mixed
    r = settle_report(res.counts)
    assert r["all"]["stored"] == states.num_states == MIXED.num_states
    for stage in ("drops", "recombined", "all"):
        v = r[stage]
        assert v["simulated"] == v["stored"] + v["surplus"] + v["dropped"], stage
        assert v["dropped"] == sum(v["reasons"].values()) and 0 < v["settled_share"] <= 1, stage
    assert r["drops"]["simulated"] == res.counts["drops"]
    assert r["recombined"]["simulated"] == res.counts["recombined_candidates"]


def test_standing_starts_are_upright_at_the_drop_height(robot):
    from kfa.grsi.poses import inspect_poses
    from kfa.grsi.starts import sample_standing_starts

    p = GrsiParams(drop_height_min=0.1, drop_height_max=0.6, standing_tilt=0.2, standing_joint_noise=0.1)
    q = sample_standing_starts(robot, p, np.random.default_rng(0), 64)
    rep = inspect_poses(robot, q)
    assert (rep.lowest >= 0.1 - 1e-9).all() and (rep.lowest <= 0.6 + 1e-9).all()
    assert rep.self_penetration.max() <= p.start_penetration_tol
    up = quat_to_mat(q[:, 3:7])[:, 2, 2]  # world z of the pelvis z axis
    assert (up >= np.cos(0.2) - 1e-9).all()
    dev = np.abs(q[:, robot.qpos_adr] - robot.default_joint_pos)
    assert dev.max() <= 0.1 + 1e-9 and dev.mean() > 0.02


def test_drop_height_mix_produces_settled_states_with_posture_shares(robot, tmp_path):
    from kfa.grsi.info import summarize

    p = GrsiParams(num_states=12, seed=2, standing_fraction=0.5, recombine=False)
    res = generate_file(robot, p, tmp_path / "mix.npz", progress=False)
    states = load_states(tmp_path / "mix.npz", robot)
    start = states.extra["start"]
    assert states.num_states == 12 and (states.source == 0).all()
    assert set(start.tolist()) == {0, 1}  # both kinds of start stored
    assert res.counts["drops_kept"] == 12
    s = summarize(states, robot)
    assert set(s["posture_by_start"]) == {"drop so3", "drop standing"}
    for shares in s["posture_by_start"].values():
        assert abs(sum(shares.values()) - 1.0) < 1e-9
    n_standing = int((start == 1).sum())
    lying = s["posture_by_start"]["drop standing"]
    assert round(n_standing * (lying["supine"] + lying["prone"] + lying["side"])) >= 1  # they fell over
    moved = released_motion(robot, states.qpos[start == 1], states.extra["friction"][start == 1], REST_S)
    assert moved[:, 0].max() <= JOINT_TOL and moved[:, 1].max() <= BODY_TOL


def test_generate_and_info_report_the_settled_share_and_dropped_count(robot, tmp_path, capsys):
    from kfa.grsi.__main__ import main

    out = tmp_path / "short.npz"
    # a 2 s timeout leaves some drops unsettled: they are dropped, counted, and replaced
    assert main(["generate", "--num-states", "8", "--seed", "4", "--drop-fraction", "0.5", "--timeout", "2",
                 "--out", str(out), "-q"]) == 0
    text = capsys.readouterr().out
    prov = load_states(out, robot).provenance
    c = prov["counts"]
    dropped = sum(c.get(f"{s}_{r}", 0) for s in ("drops", "recombined")
                  for r in ("unsettled", "diverged", "moved", "penetrating"))
    simulated = c["drops"] + c["recombined_candidates"]
    settled = simulated - sum(c.get(f"{s}_{r}", 0) for s in ("drops", "recombined")
                              for r in ("unsettled", "diverged", "moved"))
    assert c["drops_unsettled"] > 0 and dropped > 0
    line = f"settling: {settled} of {simulated} settled ({100 * settled / simulated:.1f}%), {dropped} dropped"
    assert line in text
    assert main(["info", str(out)]) == 0
    assert line in capsys.readouterr().out
    assert main(["info", str(out), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["settling"]["all"]["dropped"] == dropped
    assert info["settling"]["all"]["settled_share"] == pytest.approx(settled / simulated)
    assert info["provenance"]["generator"] == 2


@pytest.mark.parametrize("field,value,message", [
    ("standing_fraction", 1.5, "standing_fraction: must be in [0, 1], got 1.5"),
    ("rest_joint_tol", 0.0, "rest_joint_tol: must be > 0, got 0.0"),
    ("resettle_timeout", -1.0, "resettle_timeout: must be > 0, got -1.0"),
    ("drop_height_max", -0.5, "drop_height_max: must be >= drop_height_min (0.0), got -0.5"),
    ("standing_tilt", 4.0, "standing_tilt: must be in [0, 3.14159], got 4.0"),
])
def test_bad_settling_and_start_values_are_one_line_errors(field, value, message):
    with pytest.raises(ConfigError) as err:
        params_from_config({field: value}, 8, 0, "init_state")
    assert str(err.value) == f"init_state.generate.{message}"


def test_the_fixed_time_resettle_is_gone_with_a_hint():
    with pytest.raises(ConfigError, match=r"unknown parameter 'resettle_time' \(did you mean 'resettle_timeout'\?\)"):
        params_from_config({"resettle_time": 0.3}, 8, 0, "init_state")


def test_cache_key_carries_the_generator_version(robot, monkeypatch):
    import kfa.grsi.store as store
    from kfa.grsi.cache import cache_key

    key = cache_key(robot, MIXED)
    monkeypatch.setattr(store, "GENERATOR", 1)
    assert cache_key(robot, MIXED) != key


def test_info_flags_a_generator_1_file(robot, mixed, tmp_path):
    from kfa.grsi.info import format_summary, summarize
    from kfa.grsi.store import save_states

    states, res = mixed
    prov = {k: v for k, v in states.provenance.items() if k != "generator"}
    old = save_states(tmp_path / "old.npz", robot, {"qpos": states.qpos, "source": states.source}, prov)
    text = format_summary(summarize(load_states(old, robot), robot))
    assert "generator 1 (before the settling fix)" in text and "settling: " in text
    assert "generator 1" not in format_summary(summarize(states, robot))
