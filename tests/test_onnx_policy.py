"""The onnx_policy algorithm: holosoma ONNX loading and checks, baked-reference extraction,
observation contract, and evaluation of the released policy (when ../shared is present)."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest

from conftest import REPO, SHARED, compose, exact_reset, run_kfa, shared_motion
from kfa.errors import ConfigError, MotionFileError
from kfa.evaluation.config import EvalConfig
from kfa.evaluation.protocol import evaluate
from kfa.motion.convention import G1_JOINT_ORDER
from kfa.policies.holosoma_onnx import (PolicyFileError, extract_motion, load_policy, obs_dim, policy_robot,
                                        write_extracted_motion)

onnx = pytest.importorskip("onnx")
from onnx import TensorProto, helper, numpy_helper  # noqa: E402

SHIPPED_POLICY = SHARED / "policies" / "kfa969_single_leg_stance.onnx"
J = len(G1_JOINT_ORDER)
T = 6  # frames of the synthetic baked reference


def shipped_policy() -> Path:
    if not SHIPPED_POLICY.is_file():
        pytest.skip(f"optional real data {SHIPPED_POLICY} is not present")
    return SHIPPED_POLICY


# -- synthetic holosoma-style files ---------------------------------------------------------------
def _default_angles(robot) -> dict[str, float]:
    return {n: float(v) for n, v in zip(robot.joint_names, robot.default_joint_pos)}


def _tables(robot) -> dict[str, np.ndarray]:
    """A small baked reference: joints wiggle about the default pose, the torso walks and turns."""
    t = np.arange(T)[:, None]
    default = np.array([_default_angles(robot)[n] for n in G1_JOINT_ORDER])
    yaw = 0.1 * np.arange(T)
    quat_xyzw = np.stack([np.zeros(T), np.zeros(T), np.sin(yaw / 2), np.cos(yaw / 2)], axis=1)
    return {
        "joint_pos": default + 0.05 * np.sin(t + np.arange(J)),
        "joint_vel": 0.1 * np.cos(t + np.arange(J)),
        "ref_pos_xyz": np.concatenate([0.01 * t, 0.02 * t, np.full((T, 1), 0.80)], axis=1),
        "ref_quat_xyzw": quat_xyzw,
    }


def make_policy_file(path: Path, robot, *, input_names=("obs", "time_step"), obs_width: int | None = None,
                     drop_output: str | None = None, metadata: dict | None = None, drop_meta: str | None = None,
                     dof_names: list[str] | None = None, kp_scale: dict[str, float] | None = None) -> Path:
    """Write a holosoma-contract ONNX file: actions = obs[:, :J] · 0 + 0.01, reference outputs
    gathered from baked tables at clip(time_step, 0, T−1) like the released exports."""
    names = list(dof_names or G1_JOINT_ORDER)
    D = obs_width or obs_dim(J)
    tables = _tables(robot)
    nodes = [
        helper.make_node("Cast", [input_names[1]], ["ts_i"], to=TensorProto.INT64),
        helper.make_node("Squeeze", ["ts_i", "axis1"], ["ts_sq"]),
        helper.make_node("Clip", ["ts_sq", "zero", "tmax"], ["ts"]),
        helper.make_node("MatMul", [input_names[0], "w"], ["mm"]),
        helper.make_node("Add", ["mm", "bias"], ["actions"]),
    ]
    inits = [numpy_helper.from_array(np.array([1], np.int64), "axis1"),
             numpy_helper.from_array(np.array(0, np.int64), "zero"),
             numpy_helper.from_array(np.array(T - 1, np.int64), "tmax"),
             numpy_helper.from_array(np.zeros((D, J), np.float32), "w"),
             numpy_helper.from_array(np.full((J,), 0.01, np.float32), "bias")]
    outputs = [helper.make_tensor_value_info("actions", TensorProto.FLOAT, [1, J])]
    for name, table in tables.items():
        inits.append(numpy_helper.from_array(table.astype(np.float32), f"tab_{name}"))
        nodes.append(helper.make_node("Gather", [f"tab_{name}", "ts"], [name], axis=0))
        outputs.append(helper.make_tensor_value_info(name, TensorProto.FLOAT, [1, table.shape[1]]))
    outputs = [o for o in outputs if o.name != drop_output]
    if drop_output:
        nodes = [n for n in nodes if drop_output not in n.output]
    graph = helper.make_graph(nodes, "holosoma_test", [
        helper.make_tensor_value_info(input_names[0], TensorProto.FLOAT, [1, D]),
        helper.make_tensor_value_info(input_names[1], TensorProto.FLOAT, [1, 1])], outputs, inits)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 8
    gains = {n: (float(k), float(d)) for n, k, d in zip(robot.joint_names, robot.kp, robot.kd)}
    kp = [gains.get(n, (40.0, 2.0))[0] * (kp_scale or {}).get(n, 1.0) for n in names]
    kd = [gains.get(n, (40.0, 2.0))[1] for n in names]
    meta = {"dof_names": json.dumps(names), "kp": json.dumps(kp), "kd": json.dumps(kd),
            "experiment_config": json.dumps({"robot": {"init_state": {"default_joint_angles": {
                n: _default_angles(robot).get(n, 0.0) for n in names}}},
                "simulator": {"config": {"sim": {"fps": 200, "control_decimation": 4}}},
                "observation": {"clip_observations": 100.0}})}
    meta.update(metadata or {})
    meta.pop(drop_meta, None)
    helper.set_model_props(model, meta)
    onnx.save(model, str(path))
    return path


@pytest.fixture
def policy_file(tmp_path, robot) -> Path:
    return make_policy_file(tmp_path / "synthetic.onnx", robot)


def test_synthetic_policy_loads_and_its_reference_is_extracted(policy_file, robot):
    from kfa.geometry import quat_angle
    from kfa.motion import forward_kinematics

    pol = load_policy(policy_file)
    assert pol.num_joints == J and pol.batch == 1 and pol.control_dt == pytest.approx(0.02)
    motion = extract_motion(pol, robot)
    tab = _tables(robot)
    assert motion.num_frames == T and motion.fps == pytest.approx(50.0)
    np.testing.assert_allclose(motion.joint_pos, pol.to_robot_order(robot, tab["joint_pos"]), atol=1e-6)
    # FK of the recovered root pose puts the torso exactly where the file says
    fk = forward_kinematics(robot, motion)
    torso = robot.body_id("torso_link")
    np.testing.assert_allclose(fk.pos[:, torso], tab["ref_pos_xyz"], atol=1e-6)
    assert quat_angle(fk.quat[:, torso], tab["ref_quat_xyzw"][:, [3, 0, 1, 2]]).max() < 1e-6


def test_observation_layout_and_action_conversion(policy_file, robot, make_env):
    from kfa.policies.holosoma_onnx import HolosomaController

    pol = load_policy(policy_file)
    motion = extract_motion(pol, robot)
    env = make_env(num_envs=2, motion=motion, training=False)
    exact_reset(env, np.array([2, 3]))
    ctrl = HolosomaController(pol, robot)
    obs, t = ctrl.observation(env)
    assert obs.shape == (2, obs_dim(J)) and obs.dtype == np.float32 and list(t) == [2, 3]
    np.testing.assert_allclose(obs[:, :J], 0.0)  # last action is zero right after a reset
    np.testing.assert_allclose(obs[:, 3 * J + 3:4 * J + 3], _tables(robot)["joint_pos"][[2, 3]], atol=1e-6)
    # on the reference, the torso orientation term is the identity's first two columns
    np.testing.assert_allclose(obs[:, -6:], np.tile([1, 0, 0, 1, 0, 0], (2, 1)), atol=1e-4)
    np.testing.assert_allclose(obs[:, J + 3:2 * J + 3], 0.05 * np.sin(np.array([[2], [3]]) + np.arange(J)), atol=1e-4)
    a = ctrl(env)  # target = policy default + 0.01, policy default == robot default here
    np.testing.assert_allclose(a, 0.01, atol=1e-6)
    env.advance(a)
    obs, _ = ctrl.observation(env)
    np.testing.assert_allclose(obs[:, :J], 0.01, atol=1e-6)  # last action, back in policy units


@pytest.mark.parametrize("case, match", [
    ({"input_names": ("observation", "time_step")}, "inputs are"),
    ({"obs_width": 100}, r"obs has shape \[1, 100\], expected \(batch, 154\)"),
    ({"drop_output": "ref_quat_xyzw"}, r"outputs \['ref_quat_xyzw'\] are missing"),
    ({"drop_meta": "kp"}, "metadata 'kp' is missing"),
    ({"drop_meta": "experiment_config"}, "metadata 'experiment_config' is missing"),
    ({"metadata": {"kd": "[1, 2"}}, "metadata 'kd' is not valid JSON"),
    ({"metadata": {"kp": "[1.0, 2.0]"}}, "metadata 'kp' must be 29 finite"),
    ({"metadata": {"experiment_config": "{}"}}, "lacks robot.init_state.default_joint_angles"),
])
def test_bad_policy_files_fail_with_one_line(tmp_path, robot, case, match):
    path = make_policy_file(tmp_path / "bad.onnx", robot, **case)
    with pytest.raises(PolicyFileError, match=match) as err:
        load_policy(path)
    assert "bad.onnx" in str(err.value) and "\n" not in str(err.value)


def test_not_onnx_and_missing_files(tmp_path):
    junk = tmp_path / "junk.onnx"
    junk.write_bytes(b"this is not a protobuf at all")
    with pytest.raises(PolicyFileError, match=r"junk.onnx: not a loadable ONNX model") as err:
        load_policy(junk)
    assert "\n" not in str(err.value)
    with pytest.raises(PolicyFileError, match="no such policy file"):
        load_policy(tmp_path / "absent.onnx")


def test_joint_names_the_robot_lacks(tmp_path, robot):
    names = [*G1_JOINT_ORDER[:-1], "right_wrist_twist_joint"]
    pol = load_policy(make_policy_file(tmp_path / "other.onnx", robot, dof_names=names))
    with pytest.raises(PolicyFileError, match=r"other.onnx: dof_names \['right_wrist_twist_joint'\] are not joints"):
        extract_motion(pol, robot)


def test_gain_differences_warn_and_the_policy_gains_are_used(tmp_path, robot):
    pol = load_policy(make_policy_file(tmp_path / "gains.onnx", robot, kp_scale={"left_knee_joint": 1.5}))
    knee = robot.joint_names.index("left_knee_joint")
    with pytest.warns(UserWarning, match=r"gains.onnx: PD gains differ .*left_knee_joint kp 148.6/99.1") as rec:
        adjusted = policy_robot(robot, pol, use_policy_gains=True)
    assert len(rec) == 1 and "right_knee_joint" not in str(rec[0].message)
    assert adjusted.kp[knee] == pytest.approx(1.5 * robot.kp[knee]) and robot.kp[knee] == pytest.approx(99.098)
    assert adjusted.model.actuator_gainprm[knee, 0] == pytest.approx(1.5 * robot.kp[knee])
    assert robot.model.actuator_gainprm[knee, 0] == pytest.approx(99.098)
    with pytest.warns(UserWarning, match="using the robot config's"):
        assert policy_robot(robot, pol, use_policy_gains=False) is robot
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        policy_robot(robot, load_policy(make_policy_file(tmp_path / "same.onnx", robot)))


def test_plugin_requires_a_path_and_writes_npz_only(tmp_path, policy_file):
    from kfa.launch.app import setup
    from kfa.launch.schema import validate_config

    cfg = compose(["+experiment=eval_onnx_policy", "compute=smoke"])
    with pytest.raises(ConfigError, match=r"algo.path: missing"):
        setup(validate_config(cfg), tmp_path / "run", progress=False)
    with pytest.raises(MotionFileError, match=r"\.npz"):
        write_extracted_motion(policy_file, tmp_path / "motion.csv")


# -- the released policy (../shared) ---------------------------------------------------------------
def test_extracted_motion_equals_the_shared_qpos(robot, tmp_path):
    from kfa.motion import load_motion

    ref = np.load(shared_motion("kfa969_single_leg_stance_qpos.npz"))
    out = tmp_path / "extracted.npz"
    write_extracted_motion(shipped_policy(), out, robot)
    names = [str(n) for n in ref["joint_names"]]
    for motion in (extract_motion(shipped_policy(), robot), load_motion(out, robot)):
        q = ref["qpos"]
        assert motion.num_frames == q.shape[0] == 784
        cols = [names.index(n) for n in motion.joint_names]
        np.testing.assert_allclose(motion.root_pos, q[:, :3], atol=1e-6)
        sign = np.sign(np.sum(motion.root_quat * q[:, 3:7], axis=1, keepdims=True))
        np.testing.assert_allclose(motion.root_quat, sign * q[:, 3:7], atol=1e-6)
        np.testing.assert_allclose(motion.joint_pos, q[:, 7:][:, cols], atol=1e-6)
    written = np.load(out)
    np.testing.assert_allclose(written["joint_vel"], ref["joint_vel"], atol=1e-6)


def test_released_policy_tracks_the_whole_clip(tmp_path):
    from kfa.launch.app import setup
    from kfa.launch.schema import validate_config

    cfg = compose(["+experiment=eval_onnx_policy", f"algo.path={shipped_policy()}", "eval.num_trials=2"])
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the file's gains equal kfa's G1 config up to rounding
        ctx, algo = setup(validate_config(cfg), tmp_path / "run", progress=False)
    assert ctx.motion.num_frames == 784 and "baked into the policy" in ctx.motion.source
    m = evaluate(lambda n, s: ctx.make_env(num_envs=n, training=False, init_scale=s, seed_offset=10_000),
                 algo.policy(), EvalConfig(num_trials=2, plot=False), seed=0, progress=False)
    assert m["successes"] == 2 and m["clip_frames"] == 784, m["trials"]
    assert 5.0 < m["e_mpboe"] < 40.0 and 0.0 < m["smoothness"] < 1.0
    assert all(t["final_xy_drift_m"] < 0.6 for t in m["trials"])


@pytest.mark.slow
def test_cli_evaluates_the_released_policy_without_a_motion_file(tmp_path):
    policy = shipped_policy()
    run_dir = tmp_path / "run"
    res = run_kfa(["+experiment=eval_onnx_policy", f"algo.path={policy}", "eval.num_trials=1",
                   "eval.continue_after_failure=true", "eval.recovery_trials=0", "eval.video=false",
                   f"hydra.run.dir={run_dir}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    m = json.loads((run_dir / "metrics.json").read_text())
    assert m["algorithm"] == "onnx_policy" and m["successes"] == 1 and m["trials"][0]["bad_frames"] == 0
    assert m["budget"]["policy_file"] == str(policy) and "baked into the policy" in m["motion"]
    bad = run_kfa(["+experiment=eval_onnx_policy", f"algo.path={tmp_path / 'nope.onnx'}",
                   f"hydra.run.dir={tmp_path / 'bad'}"], cwd=REPO)
    assert bad.returncode == 2 and "nope.onnx: no such policy file" in bad.stderr


def test_data_tool_writes_the_extracted_motion(tmp_path):
    import subprocess
    import sys

    out = tmp_path / "kfa969.npz"
    res = subprocess.run([sys.executable, "-m", "kfa.data", "extract-motion", str(shipped_policy()), str(out)],
                         capture_output=True, text=True, timeout=300, cwd=REPO)
    assert res.returncode == 0, res.stderr
    ref = np.load(shared_motion("kfa969_single_leg_stance_qpos.npz"))
    q = np.load(out)["qpos"]
    assert q.shape == (784, 36) and np.abs(np.abs(q) - np.abs(ref["qpos"])).max() < 1e-6
    bad = subprocess.run([sys.executable, "-m", "kfa.data", "extract-motion", str(out), str(tmp_path / "x.npz")],
                         capture_output=True, text=True, timeout=300, cwd=REPO)
    assert bad.returncode == 2 and "not a loadable ONNX model" in bad.stderr and len(bad.stderr.strip().splitlines()) == 1
