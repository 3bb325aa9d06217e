"""``policy.onnx``: a trained policy for deployment, in holosoma's whole-body-tracking format.

An algorithm offers export with ``onnx_module() -> torch.nn.Module``: raw (un-normalised)
observation group ``policy``, float32 (B, D) → actions (B, J) in env action units (PD target =
default pose + env.action_scale · action), observation normalisation inside. The file
(checked by :func:`kfa.policies.holosoma_onnx.load_policy`, J = robot joints in robot order):

* inputs ``obs`` (B, D) and ``time_step`` (B, 1) float32, B dynamic; ``time_step`` is the
  reference frame at the control rate, clamped to [0, T−1].
* outputs ``actions`` (B, J) = action_scale · action, so PD target = default pose + 1.0 · actions
  (rad, holosoma's convention); the reference baked in at ``time_step``: ``joint_pos`` (B, J) rad,
  ``joint_vel`` (B, J) rad/s, anchor (torso) ``ref_pos_xyz`` (B, 3) m and ``ref_quat_xyzw``
  (B, 4), world frame, xyzw; and ``kfa_actions`` (B, J), the action in env units (exact round
  trip for kfa; other readers ignore it).
* metadata, every value JSON: holosoma's ``dof_names``, ``kp`` (N·m/rad), ``kd`` (N·m·s/rad),
  ``experiment_config`` (``robot.init_state.default_joint_angles``, ``simulator.config.sim``
  fps and control_decimation), ``robot_urdf`` (kfa's kinematics, :mod:`kfa.training.urdf`); kfa's
  ``default_joint_pos`` (J,) rad, ``action_scale`` (J,), ``obs_layout`` [[term, width], ...] of
  group ``policy``, ``reference_frames`` (T of the baked table), ``kfa_motion`` (path, null =
  kfa's shipped default; sha256; format), ``kfa_config`` (the resolved run config),
  ``kfa_version``, ``algorithm``; ``init_from`` (path, SHA-256, kind) for a warm-started run.

A policy over a motion library (kfa.motion.library) cannot bake one reference: its file has the
single input ``obs`` (B, D), which carries the reference command through the terms that read the
reference, and the outputs ``actions`` and ``kfa_actions``. Its metadata adds ``kfa_library``:
``reference_input: "obs"``, ``reference_terms`` (the ``obs_layout`` entries that depend on the
reference, found by perturbing it), ``obs_slices`` ({term: [start, stop]} columns of ``obs``) and
the clips (name, frames). ``python -m kfa.export RUN --clip NAME`` writes the holosoma-format file
with one clip baked in.
"""

from __future__ import annotations

import copy
import io
import json
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf

import kfa
from kfa.errors import KfaError
from kfa.files import atomic_write, file_sha256
from kfa.motion.default_motion import SHIPPED
from kfa.policies.holosoma_onnx import INPUTS, OUTPUTS, load_policy
from kfa.training.urdf import robot_urdf

KFA_ACTIONS = "kfa_actions"
OPSET = 17
EXPORT_ATOL = 1e-5  # ONNX Runtime vs torch on the same observations, actions (env units)


class ExportError(KfaError):
    """An algorithm's onnx_module breaks the export contract."""


class _Deployed(torch.nn.Module):
    """(obs, time_step) → actions, reference at time_step, kfa_actions."""

    def __init__(self, policy: torch.nn.Module, scale: np.ndarray, ref: Any, anchor: int) -> None:
        super().__init__()
        self.policy = policy
        f32 = lambda a: torch.as_tensor(np.ascontiguousarray(a), dtype=torch.float32)  # noqa: E731
        self.register_buffer("scale", f32(scale))
        self.register_buffer("joint_pos", f32(ref.joint_pos))
        self.register_buffer("joint_vel", f32(ref.joint_vel))
        self.register_buffer("ref_pos", f32(ref.body_pos[:, anchor]))
        self.register_buffer("ref_quat_xyzw", f32(ref.body_quat[:, anchor][:, [1, 2, 3, 0]]))
        self.last = int(ref.num_frames) - 1

    def forward(self, obs: torch.Tensor, time_step: torch.Tensor):
        a = self.policy(obs)
        t = torch.clamp(time_step.long().squeeze(-1), 0, self.last)
        return a * self.scale, self.joint_pos[t], self.joint_vel[t], self.ref_pos[t], self.ref_quat_xyzw[t], a


class _LibraryPolicy(torch.nn.Module):
    """obs → actions (PD offsets, rad), kfa_actions (env units): the reference enters through obs."""

    def __init__(self, policy: torch.nn.Module, scale: np.ndarray) -> None:
        super().__init__()
        self.policy = policy
        self.register_buffer("scale", torch.as_tensor(np.ascontiguousarray(scale), dtype=torch.float32))

    def forward(self, obs: torch.Tensor):
        a = self.policy(obs)
        return a * self.scale, a


def reference_terms(env) -> list[str]:
    """Names of the ``policy`` observation terms whose value depends on the reference: the terms
    that change when every reference field of the current state is perturbed."""
    view = copy.copy(env.state)
    for k in ("ref_joint_pos", "ref_joint_vel", "ref_body_pos_w", "ref_body_lin_vel_w", "ref_body_ang_vel_w"):
        setattr(view, k, getattr(view, k) + 0.1)
    q = view.ref_body_quat_w
    view.ref_body_quat_w = q[..., [1, 0, 3, 2]] * np.array([-1.0, 1.0, 1.0, -1.0])  # another unit quaternion
    view.update_relative()
    base = env.observations.compute(env.state, noise=False)["policy"]
    moved = env.observations.compute(view, noise=False)["policy"]
    out, start = [], 0
    for name, width in env.observations.layout("policy"):
        if not np.allclose(base[:, start:start + width], moved[:, start:start + width]):
            out.append(name)
        start += width
    env.observe()  # the env's own observation again
    return out


def obs_slices(env) -> dict[str, list[int]]:
    """{term: [start, stop]}: the columns of the ``policy`` observation each term fills."""
    out, start = {}, 0
    for name, width in env.observations.layout("policy"):
        out[name] = [start, start + int(width)]
        start += int(width)
    return out


def _motion_record(cfg: DictConfig) -> dict[str, Any]:
    given = cfg.motion.get("path")
    file = Path(str(given)).expanduser().resolve() if given else SHIPPED
    digest = file_sha256(file) if file.is_file() else None
    return {"path": str(file) if given else None, "sha256": digest, "format": str(cfg.motion.get("format", "auto"))}


def policy_metadata(env, cfg: DictConfig, algorithm_name: str) -> dict[str, Any]:
    """The metadata of ``policy.onnx`` for a policy trained in ``env`` under ``cfg`` (plain values)."""
    robot = env.robot
    names = list(robot.joint_names)
    physics_dt, decimation = float(env.cfg.physics_dt), int(env.cfg.decimation)
    fps = 1.0 / physics_dt
    return {
        "dof_names": names,
        "kp": [float(v) for v in robot.kp],
        "kd": [float(v) for v in robot.kd],
        "experiment_config": {
            "robot": {"dof_names": names, "init_state": {
                "default_joint_angles": {n: float(v) for n, v in zip(names, robot.default_joint_pos)}}},
            "simulator": {"config": {"sim": {"fps": round(fps) if abs(fps - round(fps)) < 1e-9 else fps,
                                             "control_decimation": decimation}}},
        },
        "robot_urdf": robot_urdf(robot),
        "default_joint_pos": [float(v) for v in robot.default_joint_pos],
        "action_scale": [float(v) for v in env.action_scale],
        "obs_layout": [[n, int(w)] for n, w in env.observations.layout("policy")],
        "reference_frames": int(env.ref.num_frames),
        "kfa_motion": _motion_record(cfg),
        "kfa_config": OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) else cfg,
        "kfa_version": kfa.__version__,
        "algorithm": str(algorithm_name),
    }


def _session(data: bytes):
    import onnxruntime as ort

    opts = ort.SessionOptions()
    opts.intra_op_num_threads = 1
    opts.inter_op_num_threads = 1
    opts.log_severity_level = 3
    return ort.InferenceSession(data, opts, providers=["CPUExecutionProvider"])


def export_policy(path: str | Path, module: torch.nn.Module, env, cfg: DictConfig, algorithm_name: str,
                  extra_metadata: dict[str, Any] | None = None) -> Path:
    """Write ``module`` (see the module docstring) with ``env``'s reference and layout as
    ``path``, atomically; returns the path. ``env`` is a (1-environment) evaluation env of the
    run: its observation layout, reference, robot gains, default pose and action scale go in;
    ``extra_metadata`` (JSON values, e.g. a warm start's ``init_from``) is added."""
    import onnx
    from onnx import helper

    path = Path(path)
    policy = copy.deepcopy(module).to("cpu").eval()
    D = int(env.obs["policy"].shape[1])
    J = int(env.num_actions)
    obs = torch.as_tensor(np.ascontiguousarray(env.obs["policy"]), dtype=torch.float32)
    sample = torch.cat([obs, obs + 0.1 * torch.randn(2, D, generator=torch.Generator().manual_seed(0))])
    with torch.inference_mode():
        try:
            want = policy(sample)
        except Exception as exc:
            raise ExportError(f"{algorithm_name}.onnx_module: does not take the policy observation (B, {D}) "
                              f"({type(exc).__name__}: {' '.join(str(exc).split())[:200]})") from None
    if not isinstance(want, torch.Tensor) or tuple(want.shape) != (len(sample), J):
        got = tuple(want.shape) if isinstance(want, torch.Tensor) else type(want).__name__
        raise ExportError(f"{algorithm_name}.onnx_module: maps (B, {D}) to {got}, expected (B, {J}) actions")
    library = env.ref.num_clips > 1
    if library:
        wrapper, inputs, names, args = _LibraryPolicy(policy, env.action_scale).eval(), ["obs"], ["actions", KFA_ACTIONS], \
            (obs[:1],)
    else:
        wrapper, inputs, names = _Deployed(policy, env.action_scale, env.ref, env.state.anchor).eval(), list(INPUTS), \
            [*OUTPUTS, KFA_ACTIONS]
        args = (obs[:1], torch.zeros(1, 1))
    buf = io.BytesIO()
    with warnings.catch_warnings(), torch.no_grad():
        warnings.simplefilter("ignore")  # the TorchScript exporter's deprecation and tracer notes
        torch.onnx.export(wrapper, args, buf, input_names=inputs, output_names=names,
                          dynamic_axes={n: {0: "batch"} for n in (*inputs, *names)}, opset_version=OPSET,
                          dynamo=False)
    model = onnx.load_from_string(buf.getvalue())
    meta = policy_metadata(env, cfg, algorithm_name)
    if library:
        meta["kfa_library"] = {"reference_input": "obs", "reference_terms": reference_terms(env),
                               "obs_slices": obs_slices(env),
                               "clips": [{"name": n, "frames": int(f)} for n, f in zip(env.ref.clip_names,
                                                                                       env.ref.clip_frames)]}
    meta.update(extra_metadata or {})
    helper.set_model_props(model, {k: json.dumps(v) for k, v in meta.items()})
    data = model.SerializeToString()
    feed = {"obs": sample.numpy()} if library else {"obs": sample.numpy(), "time_step": np.zeros((len(sample), 1), np.float32)}
    got = _session(data).run([KFA_ACTIONS], feed)[0]
    err = float(np.abs(got - want.numpy()).max())
    if not err <= EXPORT_ATOL:
        raise ExportError(f"{path}: the exported graph's actions differ from {algorithm_name}'s by {err:.3g} "
                          f"(> {EXPORT_ATOL})")

    def write(tmp: Path) -> None:
        tmp.write_bytes(data)
        load_policy(tmp)  # holosoma's contract, checked on the file itself

    atomic_write(path, write)
    return path
