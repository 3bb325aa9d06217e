"""policy.onnx (kfa.training.export): the file contract, the generated URDF, the observation set
holosoma_wbt, onnx_policy on kfa's own files, and the native ↔ ONNX round trip."""

from __future__ import annotations

import json
import math
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pytest
import torch
from scipy.spatial.transform import Rotation
from tensordict import TensorDict

from conftest import REPO, compose, exact_reset, run_kfa

onnx = pytest.importorskip("onnx")

BEYONDMIMIC_SCALE = ["env=tracking_beyondmimic_action_scale"]  # per-joint action scale: units are exercised
HOLOSOMA_TERMS = ["actions", "base_ang_vel", "dof_pos", "dof_vel", "motion_command", "motion_ref_ori_b"]


def _actor(env, seed: int = 0):
    """An rsl-rl 6.1 actor (MLPModel, observation normaliser with non-trivial statistics) on
    ``env``'s policy group, and its ONNX module."""
    from rsl_rl.models import MLPModel

    torch.manual_seed(seed)
    obs = TensorDict({"policy": torch.as_tensor(env.obs["policy"])}, batch_size=[env.num_envs])
    model = MLPModel(obs, {"actor": ["policy"]}, "actor", env.num_actions, hidden_dims=[16], obs_normalization=True,
                     distribution_cfg={"class_name": "GaussianDistribution", "init_std": 0.5})
    D = obs["policy"].shape[1]
    model.update_normalization(TensorDict({"policy": 3.0 * torch.randn(256, D) + 1.0}, batch_size=[256]))
    model.eval()
    return model, model.as_onnx().eval()


def _export(tmp_path, make_env, overrides=(), name="policy.onnx"):
    from kfa.training.export import export_policy

    cfg = compose(["compute=smoke", *overrides])
    env = make_env(list(overrides), num_envs=1, training=False)
    model, module = _actor(env)
    path = export_policy(tmp_path / name, module, env, cfg, "rsl_ppo")
    return path, env, model, cfg


def _meta(path: Path) -> dict:
    """Every metadata value parsed as JSON, as holosoma's inference does."""
    return {p.key: json.loads(p.value) for p in onnx.load(str(path)).metadata_props}


def _set_meta(path: Path, out: Path, **changes) -> Path:
    model = onnx.load(str(path))
    props = {p.key: p.value for p in model.metadata_props}
    props.update({k: json.dumps(v) for k, v in changes.items()})
    del model.metadata_props[:]
    onnx.helper.set_model_props(model, props)
    onnx.save(model, str(out))
    return out


# -- the file -----------------------------------------------------------------------------------
def test_exported_file_keeps_holosomas_contract_and_kfas_metadata(tmp_path, make_env, robot):
    import onnxruntime as ort

    from kfa.policies.holosoma_onnx import load_policy

    path, env, model, cfg = _export(tmp_path, make_env, BEYONDMIMIC_SCALE)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["policy.onnx"]  # written atomically: no temporary left
    pol = load_policy(path)  # holosoma's contract: names, shapes, types, metadata
    D = env.obs["policy"].shape[1]
    assert pol.batch is None and pol.obs_width == D == 160  # batch dynamic; BeyondMimic's 160-d policy group
    sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    assert [i.name for i in sess.get_inputs()] == ["obs", "time_step"]
    assert [o.name for o in sess.get_outputs()] == ["actions", "joint_pos", "joint_vel", "ref_pos_xyz",
                                                    "ref_quat_xyzw", "kfa_actions"]
    # normalisation inside the graph: raw observations in, the rsl-rl actor's deterministic actions out
    raw = (4.0 * np.random.default_rng(1).standard_normal((5, D)) + 2.0).astype(np.float32)
    T = env.ref.num_frames
    ts = np.array([[0], [3], [T - 1], [T + 50], [-4]], np.float32)
    out = dict(zip([o.name for o in sess.get_outputs()], sess.run(None, {"obs": raw, "time_step": ts})))
    with torch.inference_mode():
        want = model(TensorDict({"policy": torch.as_tensor(raw)}, batch_size=[5])).numpy()
    np.testing.assert_allclose(out["kfa_actions"], want, atol=1e-5)
    assert np.abs(want).max() > 0.05  # a real signal, not zeros
    # actions are PD-target offsets (rad): target = default + 1.0 · actions = default + scale · a_env
    assert not np.allclose(env.action_scale, 1.0)
    np.testing.assert_allclose(out["actions"], env.action_scale * out["kfa_actions"], rtol=1e-6, atol=1e-7)
    # the reference at time_step (clamped to [0, T-1]): joints, torso pose, world frame, xyzw
    t = np.array([0, 3, T - 1, T - 1, 0])
    a = env.state.anchor
    np.testing.assert_allclose(out["joint_pos"], env.ref.joint_pos[t], atol=1e-6)
    np.testing.assert_allclose(out["joint_vel"], env.ref.joint_vel[t], atol=1e-5)
    np.testing.assert_allclose(out["ref_pos_xyz"], env.ref.body_pos[t, a], atol=1e-6)
    np.testing.assert_allclose(out["ref_quat_xyzw"], env.ref.body_quat[t, a][:, [1, 2, 3, 0]], atol=1e-6)
    assert robot.cfg.tracked_bodies[a] == "torso_link"

    meta = _meta(path)
    names = list(robot.joint_names)
    assert meta["dof_names"] == names
    np.testing.assert_array_equal(meta["kp"], robot.kp)
    np.testing.assert_array_equal(meta["kd"], robot.kd)
    angles = meta["experiment_config"]["robot"]["init_state"]["default_joint_angles"]
    assert [angles[n] for n in names] == list(robot.default_joint_pos) == meta["default_joint_pos"]
    assert meta["experiment_config"]["simulator"]["config"]["sim"] == {"fps": 200, "control_decimation": 4}
    assert pol.control_dt == pytest.approx(0.02) and pol.obs_clip is None
    np.testing.assert_array_equal(meta["action_scale"], env.action_scale)
    assert meta["obs_layout"] == [list(e) for e in env.observations.layout("policy")]
    assert [n for n, _ in meta["obs_layout"]][:2] == ["motion_command", "motion_anchor_pos_b"]
    from omegaconf import OmegaConf

    import kfa
    assert meta["kfa_config"] == OmegaConf.to_container(cfg, resolve=True)
    assert meta["kfa_version"] == kfa.__version__ and meta["algorithm"] == "rsl_ppo"
    assert meta["kfa_motion"]["path"] is None and len(meta["kfa_motion"]["sha256"]) == 64  # kfa's shipped default
    assert meta["robot_urdf"].startswith("<?xml")


def test_export_rejects_a_module_that_breaks_the_contract(tmp_path, make_env):
    from kfa.training.export import ExportError, export_policy

    env = make_env(num_envs=1, training=False)
    cfg = compose(["compute=smoke"])
    with pytest.raises(ExportError, match=r"maps \(B, 160\) to \(3, 7\), expected \(B, 29\)"):
        export_policy(tmp_path / "policy.onnx", torch.nn.Linear(160, 7), env, cfg, "mine")
    with pytest.raises(ExportError, match=r"does not take the policy observation \(B, 160\)"):
        export_policy(tmp_path / "policy.onnx", torch.nn.Linear(12, 29), env, cfg, "mine")
    assert list(tmp_path.iterdir()) == []


# -- the URDF in robot_urdf -------------------------------------------------------------------------
def _urdf_fk(urdf: str, root_pos, root_quat_wxyz, q: dict[str, float]) -> dict[str, tuple[np.ndarray, Rotation]]:
    """World poses of every link of ``urdf`` (its own parser: origin xyz + fixed-axis rpy, axis)."""
    tree = ET.fromstring(urdf)
    joints = {j.find("child").get("link"): j for j in tree.findall("joint")}
    poses = {"pelvis": (np.asarray(root_pos, float), Rotation.from_quat(np.asarray(root_quat_wxyz)[[1, 2, 3, 0]]))}

    def pose(link):
        if link not in poses:
            j = joints[link]
            p_pos, p_rot = pose(j.find("parent").get("link"))
            o = j.find("origin")
            xyz = np.array(o.get("xyz").split(), float)
            rot = p_rot * Rotation.from_euler("xyz", np.array(o.get("rpy").split(), float))
            if j.get("type") == "revolute":
                axis = np.array(j.find("axis").get("xyz").split(), float)
                rot = rot * Rotation.from_rotvec(axis * q[j.get("name")])
            poses[link] = (p_pos + p_rot.apply(xyz), rot)
        return poses[link]

    for link in tree.findall("link"):
        pose(link.get("name"))
    return poses


def test_generated_urdf_has_mujocos_kinematics_and_inertials(robot):
    from kfa.training.urdf import robot_urdf

    text = robot_urdf(robot)
    tree = ET.fromstring(text)
    revolute = [j.get("name") for j in tree.findall("joint") if j.get("type") == "revolute"]
    assert sorted(revolute) == sorted(robot.joint_names)  # 29 joints for pinocchio's count check
    m = robot.model
    d = mujoco.MjData(m)
    rng = np.random.default_rng(0)
    for _ in range(3):
        lo, hi = robot.joint_range.T
        q = rng.uniform(lo, hi)
        root_quat = Rotation.random(random_state=rng).as_quat()[[3, 0, 1, 2]]
        d.qpos[:3] = [0.3, -0.2, 0.8]
        d.qpos[3:7] = root_quat
        d.qpos[robot.qpos_adr] = q
        mujoco.mj_kinematics(m, d)
        poses = _urdf_fk(text, d.qpos[:3], root_quat, dict(zip(robot.joint_names, q)))
        for b in range(1, m.nbody):
            pos, rot = poses[m.body(b).name]
            np.testing.assert_allclose(pos, d.xpos[b], atol=1e-9)
            want = Rotation.from_quat(d.xquat[b][[1, 2, 3, 0]])
            assert (rot.inv() * want).magnitude() < 1e-9, m.body(b).name
    for link in tree.findall("link"):
        b = robot.body_id(link.get("name"))
        o = link.find("inertial/origin")
        np.testing.assert_allclose(np.array(o.get("xyz").split(), float), m.body_ipos[b], atol=1e-12)
        rot = Rotation.from_euler("xyz", np.array(o.get("rpy").split(), float))
        assert (rot.inv() * Rotation.from_quat(m.body_iquat[b][[1, 2, 3, 0]])).magnitude() < 1e-9
        assert float(link.find("inertial/mass").get("value")) == pytest.approx(m.body_mass[b])


def test_pinocchio_reads_the_urdf_like_holosomas_inference(robot):
    """holosoma's WBT inference builds a pinocchio model from robot_urdf for the torso orientation."""
    pin = pytest.importorskip("pinocchio")
    from kfa.training.urdf import robot_urdf

    model = pin.buildModelFromXML(robot_urdf(robot), pin.JointModelFreeFlyer())
    data = model.createData()
    names = [n for n in model.names if n not in ("universe", "root_joint")]
    assert sorted(names) == sorted(robot.joint_names)
    m = robot.model
    d = mujoco.MjData(m)
    q = np.random.default_rng(2).uniform(*robot.joint_range.T)
    root_quat = np.array([0.9, 0.1, -0.2, 0.3]) / np.linalg.norm([0.9, 0.1, -0.2, 0.3])
    d.qpos[:3], d.qpos[3:7], d.qpos[robot.qpos_adr] = [0, 0, 0.8], root_quat, q
    mujoco.mj_kinematics(m, d)
    by_name = dict(zip(robot.joint_names, q))
    config = np.concatenate([[0, 0, 0.8], root_quat[[1, 2, 3, 0]], [by_name[n] for n in names]])
    pin.framesForwardKinematics(model, data, config)
    torso = data.oMf[model.getFrameId("torso_link")]
    np.testing.assert_allclose(torso.rotation, d.xmat[robot.body_id("torso_link")].reshape(3, 3), atol=1e-9)


# -- observation set holosoma_wbt -------------------------------------------------------------------
@pytest.mark.parametrize("overrides", [[], BEYONDMIMIC_SCALE])
def test_holosoma_wbt_observation_equals_what_the_holosoma_controller_builds(tmp_path, make_env, overrides):
    """The 154-d observation kfa trains with (noise off) equals, number for number and in order,
    what onnx_policy's holosoma builder computes from the same state with the file's baked reference."""
    from kfa.policies.holosoma_onnx import HolosomaController, load_policy, obs_dim

    path, _, _, _ = _export(tmp_path, make_env, ["observation=holosoma_wbt", *overrides])
    pol = load_policy(path)
    env = make_env(["observation=holosoma_wbt", *overrides], num_envs=3, training=False)
    assert [n for n, _ in env.observations.layout("policy")] == HOLOSOMA_TERMS
    ctrl = HolosomaController(pol, env.robot)
    rng = np.random.default_rng(0)
    exact_reset(env, np.array([0, 40, 200]))
    for step in range(6):
        obs, t = ctrl.observation(env)
        assert obs.shape == env.obs["policy"].shape == (3, obs_dim(29))
        np.testing.assert_array_equal(t, env.state.time_idx)
        np.testing.assert_allclose(env.obs["policy"], obs, rtol=0, atol=2e-6, err_msg=f"step {step}")
        if step:
            assert np.abs(obs[:, :29]).max() > 0.01  # the last action is non-zero after a step
        env.advance(rng.uniform(-0.3, 0.3, (3, 29)))
        env.observe()


@pytest.mark.slow
def test_holosoma_wbt_trains_exports_and_passes_the_holosoma_contract(tmp_path, make_env):
    from kfa.policies.holosoma_onnx import HolosomaController, load_policy, obs_dim
    from kfa.policies.kfa_onnx import KfaController

    run = tmp_path / "wbt"
    res = run_kfa(["+experiment=ablation_beyondmimic", "compute=smoke", "observation=holosoma_wbt",
                   "eval.recovery_trials=0", "eval.video=false", f"hydra.run.dir={run}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    pol = load_policy(run / "policy.onnx")
    assert pol.obs_width == obs_dim(29) == 154 and pol.num_joints == 29 and pol.batch is None
    assert [n for n, _ in pol.obs_layout] == HOLOSOMA_TERMS
    # holosoma's builder and kfa's terms give the same actions from the same state
    env = make_env(["observation=holosoma_wbt"], num_envs=2, training=False)
    exact_reset(env, np.array([5, 60]))
    np.testing.assert_allclose(HolosomaController(pol, env.robot)(env), KfaController(pol, env.robot)(env), atol=1e-5)


# -- onnx_policy on kfa's own files -------------------------------------------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("algo", ["rsl_ppo", "fast_sac"])
def test_round_trip_native_and_onnx_metrics_are_equal(tmp_path, algo, request):
    """Train, export, evaluate policy.onnx through onnx_policy with the same motion and seed: the
    tracking metrics equal the native policy's (rsl_ppo: the session's smoke run, the same config
    with recovery trials and the GIF, which leave the tracking trials as they are)."""
    common = ["+experiment=ablation_beyondmimic", "compute=smoke", "eval.recovery_trials=0", "eval.video=false"]
    if algo == "rsl_ppo":
        native = request.getfixturevalue("smoke_run")
    else:
        native = tmp_path / "native"
        res = run_kfa([*common, f"algo={algo}", f"hydra.run.dir={native}"], cwd=REPO)
        assert res.returncode == 0, res.stderr[-3000:]
    assert json.loads((native / "metrics.json").read_text())["algorithm"] == algo
    back = tmp_path / "onnx"
    res = run_kfa([*common, "algo=onnx_policy", f"algo.path={native / 'policy.onnx'}", f"hydra.run.dir={back}"],
                  cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    a, b = (json.loads((d / "metrics.json").read_text()) for d in (native, back))
    assert b["algorithm"] == "onnx_policy" and b["motion"] == a["motion"]
    assert b["budget"]["reference"].startswith("the motion recorded in the policy")
    assert b["budget"]["observation"] == "kfa terms from the file's obs_layout"
    assert a["successes"] == b["successes"] and a["clip_frames"] == b["clip_frames"]
    for key in ("e_mpboe", "smoothness", "success"):
        assert abs(a[key] - b[key]) <= 1e-5, (key, a[key], b[key])
    assert len(a["trials"]) == len(b["trials"]) == 2
    for ta, tb in zip(a["trials"], b["trials"]):
        assert ta["failed_at_frame"] == tb["failed_at_frame"] and ta["success"] == tb["success"]
        for key in ("tracked_s", "e_mpboe", "smoothness", "final_xy_drift_m"):
            assert abs(ta[key] - tb[key]) <= 1e-5, (key, ta[key], tb[key])
    assert a["e_mpboe"] > 1.0  # a real measurement


def _onnx_setup(tmp_path, path: Path, *extra: str):
    from kfa.launch.app import setup
    from kfa.launch.schema import validate_config

    cfg = compose(["+experiment=eval_onnx_policy", "compute=smoke", f"algo.path={path}", *extra])
    return setup(validate_config(cfg), tmp_path / "run", progress=False)


def test_onnx_policy_runs_a_kfa_export_with_units_converted(tmp_path, make_env):
    """A file trained with per-joint action scales, run in an env with scale 1.0: the same PD
    targets as the actor in its own env."""
    path, own_env, model, _ = _export(tmp_path, make_env, BEYONDMIMIC_SCALE)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ctx, algo = _onnx_setup(tmp_path, path)
    assert ctx.motion.num_frames == own_env.ref.motion.num_frames
    assert algo.train()["reference"].startswith("the motion recorded in the policy")
    env = ctx.make_env(num_envs=2, training=False)
    try:
        assert np.allclose(env.action_scale, 1.0)
        exact_reset(env, np.array([10, 30]))
        env.advance(np.full((2, 29), 0.05))
        env.observe()
        a_run = algo.policy()(env)
        # the same state in the training units: last action = 0.05 / scale
        own = make_env(BEYONDMIMIC_SCALE, num_envs=2, training=False)
        exact_reset(own, np.array([10, 30]))
        own.advance(np.full((2, 29), 0.05) / own.action_scale)
        own.observe()
        np.testing.assert_allclose(own.obs["policy"], algo.policy().observation(env), atol=1e-5)
        with torch.inference_mode():
            a_own = model(TensorDict({"policy": torch.as_tensor(own.obs["policy"])}, batch_size=[2])).numpy()
        np.testing.assert_allclose(a_run, own.action_scale * a_own, atol=1e-5)
    finally:
        env.close()


@pytest.mark.parametrize("layout, match", [
    (lambda L: [["not_a_term", L[0][1]], *L[1:]], r"unknown observation 'not_a_term'"),
    (lambda L: [[L[0][0], L[0][1] - 1], [L[1][0], L[1][1] + 1], *L[2:]],
     r"disagrees with kfa's terms: term 'motion_command' is 58 wide here, obs_layout says 57"),
    (lambda L: L[:-1],
     r"obs has shape \[.*, 160\], expected \(batch, 131\) \(the sum of metadata 'obs_layout' widths\)"),
    (lambda L: "policy", r"metadata 'obs_layout' must be a non-empty list"),
])
def test_bad_layout_metadata_is_a_one_line_error_naming_the_file(tmp_path, make_env, layout, match):
    from kfa.policies.holosoma_onnx import PolicyFileError

    path, _, _, _ = _export(tmp_path, make_env)
    bad = _set_meta(path, tmp_path / "bad_layout.onnx", obs_layout=layout(_meta(path)["obs_layout"]))
    with pytest.raises(PolicyFileError, match=match) as err:
        _onnx_setup(tmp_path, bad)
    assert "bad_layout.onnx" in str(err.value) and "\n" not in str(err.value)
    assert not (tmp_path / "run").exists()


def test_missing_recorded_motion_falls_back_to_the_baked_reference(tmp_path, make_env):
    path, env, _, _ = _export(tmp_path, make_env)
    gone = tmp_path / "gone" / "clip.npz"
    moved = _set_meta(path, tmp_path / "moved.onnx", kfa_motion={"path": str(gone), "sha256": None, "format": "auto"})
    with pytest.warns(UserWarning, match=rf"moved.onnx: the motion it was trained on, {gone}, is not here; "
                                         r"evaluating against the reference baked into the policy \(576 frames"):
        ctx, algo = _onnx_setup(tmp_path, moved)
    assert "baked into the policy" in ctx.motion.source and ctx.motion.num_frames == env.ref.num_frames
    assert algo.train()["reference"] == "baked into the policy (recorded motion file missing)"
    np.testing.assert_allclose(ctx.motion.joint_pos, env.ref.joint_pos, atol=1e-6)
    assert math.isfinite(float(ctx.motion.root_pos.sum()))


def test_a_padded_export_is_evaluated_against_its_motion_padded_as_in_training(tmp_path, make_env, robot,
                                                                              default_motion):
    """``motion.*_default_pose_s`` at training: ``kfa.eval FILE`` pads the recorded motion the same way."""
    from kfa.motion.padding import pad_default_pose
    from kfa.training.export import export_policy

    over = ["motion.prepend_default_pose_s=0.5", "motion.append_default_pose_s=0.3"]
    padded = pad_default_pose(default_motion, robot, 0.5, 0.3)
    env = make_env(over, num_envs=1, training=False, motion=padded)
    path = export_policy(tmp_path / "policy.onnx", _actor(env)[1], env, compose(["compute=smoke", *over]), "rsl_ppo")
    ctx, algo = _onnx_setup(tmp_path, path)
    assert ctx.motion.num_frames == padded.num_frames == default_motion.num_frames + round(0.8 * default_motion.fps)
    np.testing.assert_array_equal(ctx.motion.joint_pos, padded.joint_pos)
    np.testing.assert_array_equal(ctx.motion.root_pos, padded.root_pos)
    assert "0.5 s + 0.3 s of default-pose padding" in algo.train()["reference"]


def test_app_exports_only_for_algorithms_with_onnx_module_and_a_bad_module_only_warns(tmp_path):
    from kfa.launch.app import setup, write_policy_onnx
    from kfa.launch.schema import validate_config

    ctx, _ = setup(validate_config(compose(["+experiment=ablation_beyondmimic", "compute=smoke"])), tmp_path / "run", progress=False)

    class NoExport:
        pass

    class BadExport:
        def onnx_module(self):
            return torch.nn.Linear(160, 3)

    assert write_policy_onnx(ctx, NoExport(), tmp_path / "run") is None
    with pytest.warns(UserWarning, match=r"policy.onnx not written: .*maps \(B, 160\) to \(3, 3\)"):
        assert write_policy_onnx(ctx, BadExport(), tmp_path / "run") is None
    assert not (tmp_path / "run" / "policy.onnx").exists()
