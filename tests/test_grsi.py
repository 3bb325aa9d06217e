"""GRSI (kfa.grsi, the grsi init-state plugin, python -m kfa.grsi) on real MuJoCo, at small sizes."""

from __future__ import annotations

import json
import subprocess
from dataclasses import replace
from pathlib import Path

import mujoco
import numpy as np
import pytest

from conftest import compose
from warm_process import run_module
from kfa.errors import ConfigError
from kfa.files import file_sha256
from kfa.geometry import quat_angle, quat_from_euler_xyz
from kfa.grsi import GrsiFileError, GrsiParams, cache_dir, cache_path, ensure_states, generate_file, load_states
from kfa.grsi.cache import cache_key
from kfa.grsi.info import POSTURES, posture
from kfa.grsi.model import with_floor_friction, zero_torque_model
from kfa.grsi.poses import inspect_poses
from kfa.grsi.starts import sample_starts
from kfa.grsi.store import states_sha256

REPO = Path(__file__).resolve().parents[1]
MOTION = REPO / "kfa" / "assets" / "motions" / "default_horse_punch_single_leg.npz"
SMALL = GrsiParams(num_states=40, seed=3, drop_fraction=0.5)  # 20 drops, the rest recombined
TINY = GrsiParams(num_states=10, seed=5, drop_fraction=0.6, timeout=3.0)


@pytest.fixture(scope="module")
def generated(robot, tmp_path_factory):
    path = tmp_path_factory.mktemp("grsi") / "small.npz"
    res = generate_file(robot, SMALL, path, progress=False)
    return path, res


def _arrays(path: Path) -> dict[str, np.ndarray]:
    with np.load(path) as z:
        return {k: z[k] for k in z.files}


def test_settled_drops_are_finite_within_limits_on_the_floor_and_still(robot, generated):
    path, res = generated
    s = load_states(path, robot)
    assert s.num_states == SMALL.num_states and s.qpos.shape == (SMALL.num_states, robot.model.nq)
    drops = s.source == 0
    assert drops.sum() == res.counts["drops_kept"] >= 2
    q = s.qpos
    assert np.isfinite(q).all()
    lo, hi = robot.joint_range.T
    j = q[:, robot.qpos_adr]
    assert (j >= lo).all() and (j <= hi).all()
    np.testing.assert_allclose(np.linalg.norm(q[:, 3:7], axis=1), 1.0, atol=1e-12)
    assert (q[:, :2] == 0).all()
    rep = inspect_poses(robot, q)
    np.testing.assert_allclose(rep.lowest, 0.0, atol=1e-9)  # re-grounded: touching, not sunk
    assert rep.self_penetration.max() <= SMALL.penetration_tol
    speed = s.extra["final_speed"][drops]
    assert (speed[:, 0] < SMALL.joint_speed_tol).all()
    assert (speed[:, 1] < SMALL.root_lin_speed_tol).all() and (speed[:, 2] < SMALL.root_ang_speed_tol).all()
    assert (s.extra["settle_time"][drops] >= SMALL.hold_time).all()
    assert (s.extra["sink"][drops] > 0).all()  # MuJoCo's soft contact had let them sink

    # a stored drop, released again under zero torque, stays where it lies
    m = zero_torque_model(robot)
    d = mujoco.MjData(m)
    d.qpos[:] = q[np.flatnonzero(drops)[0]]
    for _ in range(100):
        mujoco.mj_step(m, d)
    assert np.linalg.norm(d.qpos[:3] - q[np.flatnonzero(drops)[0], :3]) < 0.02
    assert np.abs(d.qvel).max() < 0.5


def test_zero_torque_model_applies_no_actuator_force_during_a_drop(robot):
    m = zero_torque_model(robot)
    q0 = sample_starts(robot, SMALL, np.random.default_rng(0), 1)[0]
    forces = []
    for model in (robot.model, m):
        d = mujoco.MjData(model)
        d.qpos[:] = q0
        d.ctrl[:] = 0.5  # a PD target the servos would pull toward
        peak = 0.0
        for _ in range(200):
            mujoco.mj_step(model, d)
            peak = max(peak, np.abs(d.actuator_force).max(), np.abs(d.qfrc_actuator).max())
        forces.append(peak)
    assert forces[0] > 1.0 and forces[1] == 0.0
    np.testing.assert_array_equal(m.dof_armature, robot.model.dof_armature)
    np.testing.assert_array_equal(m.dof_frictionloss, robot.model.dof_frictionloss)
    np.testing.assert_array_equal(m.dof_damping, robot.model.dof_damping)


def test_floor_friction_variant_sets_every_floor_contact(robot):
    m = with_floor_friction(zero_torque_model(robot), robot.cfg.floor_geom, 0.37)
    d = mujoco.MjData(m)
    d.qpos[:] = robot.default_qpos()
    d.qpos[2] = 0.2  # sunk: feet, shins and thighs touch the floor
    mujoco.mj_forward(m, d)
    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, robot.cfg.floor_geom)
    c = d.contact
    on_floor = (c.geom[: d.ncon] == floor).any(axis=1)
    assert on_floor.sum() > 10
    np.testing.assert_allclose(c.friction[: d.ncon][on_floor, 0], 0.37)


def test_same_seed_gives_identical_arrays_whatever_the_threads_and_batch(robot, tmp_path):
    a = generate_file(robot, replace(TINY, nthread=1, batch_size=4), tmp_path / "a.npz", progress=False)
    generate_file(robot, replace(TINY, nthread=2, batch_size=16), tmp_path / "b.npz", progress=False)
    generate_file(robot, replace(TINY, seed=6), tmp_path / "c.npz", progress=False)
    A, B, C = (_arrays(tmp_path / f"{k}.npz") for k in "abc")
    for k in ("qpos", "source", "parent", "friction", "settle_time", "final_speed", "sink", "joint_names"):
        np.testing.assert_array_equal(A[k], B[k], err_msg=k)
    assert not np.array_equal(A["qpos"], C["qpos"])
    prov = json.loads(str(A["provenance"]))
    assert prov["params"]["seed"] == TINY.seed and prov["seed"] == TINY.seed and len(prov["model_hash"]) == 64
    assert prov["counts"] == a.counts and prov["kfa_version"]
    assert cache_key(robot, replace(TINY, nthread=1)) == cache_key(robot, replace(TINY, nthread=2, batch_size=7))
    assert cache_key(robot, TINY) != cache_key(robot, replace(TINY, seed=6))


def test_recombined_states_record_their_parents_and_are_regrounded(robot, generated):
    path, res = generated
    s = load_states(path, robot)
    rec = np.flatnonzero(s.source == 1)
    nd = int((s.source == 0).sum())
    assert len(rec) == SMALL.num_states - nd == res.counts["recombined_kept"] > 0
    assert (s.source[:nd] == 0).all()  # drops first, then recombined
    par = s.extra["parent"]
    assert (par[:nd] == -1).all()
    i, j = par[rec, 0], par[rec, 1]
    assert ((i >= 0) & (i < nd) & (j >= 0) & (j < nd) & (i != j)).all()
    assert len({(a, b) for a, b in zip(i, j)}) == len(rec)  # no pair twice
    np.testing.assert_allclose(inspect_poses(robot, s.qpos[rec]).lowest, 0.0, atol=1e-9)
    # re-settled, each state is still nearer its recorded parents than other drops are
    J = robot.qpos_adr
    q = s.qpos
    d_joint = np.abs(q[rec][:, J] - q[j][:, J]).mean()
    d_joint_other = np.abs(q[rec][:, J] - q[(j + 1) % nd][:, J]).mean()
    assert d_joint < 0.6 * d_joint_other
    a_rot = quat_angle(q[rec, 3:7], q[i, 3:7]).mean()
    a_rot_other = quat_angle(q[rec, 3:7], q[(i + 1) % nd, 3:7]).mean()
    assert a_rot < 0.6 * a_rot_other
    c = res.counts
    assert c["recombined_candidates"] == c["recombined_kept"] + c["recombined_surplus"] + c["recombined_diverged"] \
        + c["recombined_penetrating"] + c["recombined_unsettled"]


def _write(path: Path, **arrays) -> Path:
    np.savez(path, **arrays)
    return path


def test_states_digest_ignores_the_provenance_and_sees_every_array(generated, tmp_path):
    good = _arrays(generated[0])
    prov = json.loads(str(good["provenance"]))
    again = _write(tmp_path / "again.npz", **{**good, "provenance": np.array(json.dumps({**prov, "seconds": -1.0}))})
    assert file_sha256(again) != file_sha256(generated[0])
    assert states_sha256(again) == states_sha256(generated[0])
    q = good["qpos"].copy()
    q[0, 9] += 1e-9
    moved = _write(tmp_path / "moved.npz", **{**good, "qpos": q})
    dropped = _write(tmp_path / "dropped.npz", **{k: v for k, v in good.items() if k != "friction"})
    assert len({states_sha256(p) for p in (generated[0], moved, dropped)}) == 3


@pytest.mark.parametrize("case", ["missing", "garbage", "motion", "joint_names", "nan", "limits", "penetrating"])
def test_load_states_rejects_bad_files_with_one_line(robot, generated, tmp_path, case):
    good = _arrays(generated[0])
    q = good["qpos"].copy()
    path = tmp_path / f"{case}.npz"
    expect = {"missing": "no such GRSI state file", "garbage": "not a readable .npz", "motion": "not a GRSI state file",
              "joint_names": "joint_names differ", "nan": "non-finite", "limits": "outside its limits",
              "penetrating": "penetrates the floor"}[case]
    if case == "garbage":
        path.write_text("not a zip file")
    elif case == "motion":
        path = MOTION
    elif case == "joint_names":
        names = good["joint_names"].copy()
        names[[0, 6]] = names[[6, 0]]
        _write(path, **{**good, "joint_names": names})
    elif case == "nan":
        q[3, 10] = np.nan
        _write(path, **{**good, "qpos": q})
    elif case == "limits":
        q[2, robot.qpos_adr[3]] = robot.joint_range[3, 1] + 0.05
        _write(path, **{**good, "qpos": q})
    elif case == "penetrating":
        q[4, 2] -= 0.03
        _write(path, **{**good, "qpos": q})
    with pytest.raises(GrsiFileError) as err:
        load_states(path, robot)
    msg = str(err.value)
    assert "\n" not in msg and str(path) in msg and expect in msg


def test_cache_dir_precedence(monkeypatch, tmp_path):
    monkeypatch.delenv("KFA_CACHE_DIR", raising=False)
    monkeypatch.delenv("XDG_CACHE_HOME", raising=False)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert cache_dir() == tmp_path / "home" / ".cache" / "kfa" / "grsi"
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir() == tmp_path / "xdg" / "kfa" / "grsi"
    monkeypatch.setenv("KFA_CACHE_DIR", str(tmp_path / "kfa"))
    assert cache_dir() == tmp_path / "kfa" / "grsi"


def test_cache_generates_once_and_reuses(robot, monkeypatch, tmp_path):
    from kfa.env.reference import Reference
    from kfa.motion import load_motion
    from kfa.plugins.init_state.grsi import GrsiInitState, Params

    monkeypatch.setenv("KFA_CACHE_DIR", str(tmp_path))
    p = ensure_states(robot, TINY, progress=False)
    assert p == cache_path(robot, TINY) and p.parent == tmp_path / "grsi" and p.is_file()
    stamp = p.stat().st_mtime_ns
    assert ensure_states(robot, replace(TINY, nthread=1), progress=False) == p
    assert p.stat().st_mtime_ns == stamp and sorted(x.name for x in p.parent.iterdir()) == [p.name]
    # the plugin with no path uses the same cached set (no new file) ...
    ref = Reference.build(robot, load_motion(MOTION, robot), 0.02)
    gen = {k: getattr(TINY, k) for k in ("drop_fraction", "timeout")}
    init = GrsiInitState(Params(num_states=TINY.num_states, seed=TINY.seed, generate=gen), robot, ref,
                         np.random.default_rng(0))
    assert init.states.path == p and p.stat().st_mtime_ns == stamp
    # ... and a misspelt override is a one-line config error naming the key
    with pytest.raises(ConfigError, match=r"init_state\.generate: unknown parameter 'timout'.*did you mean 'timeout'"):
        GrsiInitState(Params(generate={"timout": 2.0}), robot, ref, np.random.default_rng(0))
    with pytest.raises(ConfigError, match=r"init_state\.generate\.num_states: set init_state\.num_states"):
        GrsiInitState(Params(generate={"num_states": 8}), robot, ref, np.random.default_rng(0))
    with pytest.raises(ConfigError, match=r"init_state\.generate\.timeout: must be > 0"):
        GrsiInitState(Params(generate={"timeout": -1.0}), robot, ref, np.random.default_rng(0))


def test_grsi_plugin_samples_uniformly_at_the_reference_xy_with_zero_velocity(robot, default_motion, generated):
    from omegaconf import OmegaConf

    from kfa.env.reference import Reference
    from kfa.registry import REGISTRY

    path = generated[0]
    node = OmegaConf.create(OmegaConf.to_container(compose(["init_state=grsi"]).init_state, resolve=True))
    node.path = str(path)  # the shipped grsi.yaml as composed (num_states comes from compute)
    plugin, params = REGISTRY.named("init_state", node, "init_state")
    ref = Reference.build(robot, default_motion, 0.02)
    init = plugin.obj(params, robot, ref, np.random.default_rng(1))
    stored = load_states(path, robot).qpos
    M = len(stored)
    rng = np.random.default_rng(2)
    t0 = rng.integers(0, ref.num_frames, size=200 * M)
    qpos, qvel = init.sample(t0)
    assert qpos.shape == (len(t0), robot.model.nq) and qvel.shape == (len(t0), robot.model.nv)
    assert (qvel == 0).all()
    np.testing.assert_array_equal(qpos[:, :2], ref.root_pos[t0, :2])
    match = (np.abs(qpos[:, None, 2:] - stored[None, :, 2:]).max(axis=2) == 0)
    assert (match.sum(axis=1) >= 1).all()  # every sample is a stored state (height, orientation, joints)
    counts = np.bincount(match.argmax(axis=1), minlength=M)
    assert (np.abs(counts - 200) < 5 * np.sqrt(200)).all()  # uniform: each state ≈ 200 times


def test_init_state_grsi_trains_and_evaluates_end_to_end(generated, tmp_path):
    """init_state=grsi (docs/grsi.md): every episode starts fallen, in training and in evaluation;
    evaluation's noise factor is the env's argument, so a source without ``scale`` works too."""
    from conftest import run_kfa

    out = tmp_path / "run"
    res = run_kfa(["+experiment=ablation_beyondmimic", "compute=smoke", "init_state=grsi",
                   f"init_state.path={generated[0]}", "eval.video=false", f"hydra.run.dir={out}"], cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["num_trials"] >= 1 and metrics["successes"] == 0  # a fallen start is not tracking


def test_posture_rule():
    roll = np.array([0.0, 0.0, 0.0, np.pi / 2, 0.0, np.pi])
    pitch = np.array([0.0, -np.pi / 2, np.pi / 2, 0.0, 0.2, 0.0])
    yaw = np.array([0.0, 0.0, 0.0, 0.0, 1.0, 0.0])
    q = quat_from_euler_xyz(roll, pitch, yaw)  # torso orientations, world frame, wxyz
    assert [POSTURES[k] for k in posture(q)] == ["sitting", "supine", "prone", "side", "sitting", "inverted"]


def _cli(args: list[str], cwd: Path) -> subprocess.CompletedProcess:
    return run_module("kfa.grsi", args, cwd, timeout=300)


def test_cli_generate_info_plot_from_another_directory(robot, tmp_path):
    work = tmp_path / "elsewhere"
    work.mkdir()
    r = _cli(["generate", "--num-states", "10", "--seed", "5", "--drop-fraction", "0.6", "--timeout", "3",
              "--nthread", "2", "--out", "states.npz", "-q"], work)
    assert r.returncode == 0, r.stderr
    assert "states.npz: 10 states" in r.stdout
    s = load_states(work / "states.npz", robot)
    assert s.provenance["params"]["timeout"] == 3.0 and s.provenance["params"]["drop_fraction"] == 0.6

    r = _cli(["info", "states.npz"], work)
    assert r.returncode == 0, r.stderr
    for text in ("torso_link height (m)", "supine", "prone", "sitting", "speed at the end of settling, drop",
                 "states:         10"):
        assert text in r.stdout, text
    r = _cli(["info", "states.npz", "--json"], work)
    info = json.loads(r.stdout)
    assert sum(info["source"].values()) == 10 and abs(sum(info["posture"].values()) - 1.0) < 1e-9

    r = _cli(["info", str(MOTION)], work)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "not a GRSI state file" in r.stderr
    r = _cli(["generate", "--num-states", "0", "--out", "x.npz"], work)
    assert r.returncode == 2 and "--num-states: must be > 0" in r.stderr and not (work / "x.npz").exists()

    r = _cli(["plot", "states.npz", "--out", "sheet.png", "--num", "16"], work)
    assert r.returncode == 0, r.stderr
    if "no OpenGL rendering available" in r.stderr:
        pytest.skip(f"offscreen rendering unavailable: {r.stderr.strip()}")
    from PIL import Image

    with Image.open(work / "sheet.png") as img:
        assert img.size == (4 * 240, 3 * 180)  # 10 states: a 4 × 3 grid of 240 × 180 tiles
        assert np.asarray(img).std() > 5


def test_contact_sheet_paints_each_robot_in_its_postures_colour(robot, generated, tmp_path):
    """Supine (chest up) robots are blue, prone (chest down) ones orange: checked on the pixels
    of each tile of the written PNG, below its label."""
    from PIL import Image

    from kfa.grsi.plot import POSTURE_COLOURS

    states = load_states(generated[0], robot)
    anchor = robot.body_id(robot.cfg.anchor_body)
    pose = [POSTURES[k] for k in posture(inspect_poses(robot, states.qpos).body_quat[:, anchor])]
    assert {"supine", "prone"} <= set(pose)
    n = states.num_states  # every state: the tiles are in file order
    r = _cli(["plot", str(generated[0]), "--out", "sheet.png", "--num", str(n)], tmp_path)
    assert r.returncode == 0, r.stderr
    if "no OpenGL rendering available" in r.stderr:
        pytest.skip(f"offscreen rendering unavailable: {r.stderr.strip()}")
    sheet = np.asarray(Image.open(tmp_path / "sheet.png").convert("RGB")).astype(int)
    cols, (w, h) = int(np.ceil(np.sqrt(n))), (240, 180)
    for k, name in enumerate(pose):
        tile = sheet[(k // cols) * h + 16:(k // cols + 1) * h, (k % cols) * w:(k % cols + 1) * w].reshape(-1, 3)
        robot_px = tile[tile.max(axis=1) - tile.min(axis=1) > 80]  # saturated: the robot, not the grey-blue floor
        assert len(robot_px) > 100, (k, name)
        r, g, b = robot_px.mean(axis=0)
        if name == "supine":
            assert b > r + 60 and POSTURE_COLOURS[name][2] > POSTURE_COLOURS[name][0], (k, name, (r, g, b))
        elif name == "prone":
            assert r > b + 60 and POSTURE_COLOURS[name][0] > POSTURE_COLOURS[name][2], (k, name, (r, g, b))
