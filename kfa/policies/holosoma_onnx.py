"""holosoma whole-body-tracking policies exported to ONNX (e.g. the KungFuAthlete release).

The file contract, checked by :func:`load_policy` (J = number of joints in ``dof_names``):

* inputs ``obs`` (B, 5J + 9) and ``time_step`` (B, 1), float32; B is 1 or dynamic. A file with
  metadata ``obs_layout`` ([[term, width], ...], kfa's export: :mod:`kfa.training.export`) has
  ``obs`` (B, Σ width) instead.
* outputs ``actions`` (B, J): PD target = the policy's default pose + 1.0 · action (rad);
  the baked reference at ``time_step``: ``joint_pos`` (B, J) rad, ``joint_vel`` (B, J) rad/s,
  torso ``ref_pos_xyz`` (B, 3) m and ``ref_quat_xyzw`` (B, 4), world frame, **xyzw**.
* metadata ``dof_names``, ``kp``, ``kd`` (JSON lists in the policy's joint order) and
  ``experiment_config`` (JSON; ``robot.init_state.default_joint_angles`` is the default pose);
  optional ``reference_frames`` (JSON int, kfa exports: the baked table's length).

Observation (holosoma concatenates its terms sorted by name), policy joint order:
last action J | pelvis angular velocity in the pelvis frame 3 (rad/s) | joint positions minus the
default pose J | joint velocities J | reference joint positions J and velocities J at
``time_step`` | first two columns of R(robot torso)ᵀ·R(reference torso), world torso orientations,
flattened row by row 6.
"""

from __future__ import annotations

import copy
import json
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from kfa.errors import KfaError, MotionFileError
from kfa.files import atomic_write
from kfa.geometry import mat_first_two_columns, quat_apply, quat_apply_inv, quat_conj, quat_mul, quat_normalize
from kfa.motion.convention import xyzw_to_wxyz
from kfa.motion.motion import Motion
from kfa.robot import default_robot, set_pd_gains

INPUTS = ("obs", "time_step")
REF_OUTPUTS = ("joint_pos", "joint_vel", "ref_pos_xyz", "ref_quat_xyzw")
OUTPUTS = ("actions", *REF_OUTPUTS)
METADATA = ("dof_names", "kp", "kd", "experiment_config")
GAIN_RTOL = 1e-3  # relative kp/kd differences below this are rounding, not a different robot


class PolicyFileError(KfaError):
    """A policy file is missing, not ONNX, or breaks the holosoma ONNX contract."""


def obs_dim(num_joints: int) -> int:
    """Length of the actor observation for ``num_joints`` joints (154 for the G1's 29)."""
    return 5 * num_joints + 9


@dataclass
class PolicyReference:
    """The reference motion baked into a policy, in the policy's joint order, at ``fps``.

    joint_pos (T, J) rad; joint_vel (T, J) rad/s; torso_pos (T, 3) m and torso_quat (T, 4) wxyz,
    world frame.
    """

    fps: float
    joint_pos: np.ndarray
    joint_vel: np.ndarray
    torso_pos: np.ndarray
    torso_quat: np.ndarray

    @property
    def num_frames(self) -> int:
        return int(self.joint_pos.shape[0])


@dataclass
class HolosomaPolicy:
    """A loaded, checked policy file. Arrays are in the policy's joint order (``dof_names``)."""

    path: Path
    session: Any  # onnxruntime.InferenceSession
    dof_names: list[str]
    kp: np.ndarray  # (J,) N·m/rad
    kd: np.ndarray  # (J,) N·m·s/rad
    default_joint_pos: np.ndarray  # (J,) rad
    batch: int | None  # fixed batch size of the inputs, None if dynamic
    control_dt: float  # s, one policy step
    obs_clip: float | None  # holosoma clips observations to ±obs_clip
    obs_width: int  # D of the obs input: 5J+9, or the sum of obs_layout's widths
    experiment_config: dict = field(repr=False)
    metadata: dict = field(repr=False, default_factory=dict)
    _reference: PolicyReference | None = field(default=None, repr=False)

    @property
    def num_joints(self) -> int:
        return len(self.dof_names)

    @property
    def is_library(self) -> bool:
        """A kfa export of a policy over a motion library: input ``obs`` only, no baked reference."""
        return "kfa_library" in self.metadata

    @property
    def obs_layout(self) -> list[tuple[str, int]] | None:
        """[(term, width), ...] of a kfa export's observation (metadata ``obs_layout``), else None."""
        layout = json.loads(self.metadata["obs_layout"]) if "obs_layout" in self.metadata else None
        return None if layout is None else [(str(n), int(w)) for n, w in layout]

    def run(self, obs: np.ndarray, time_step: np.ndarray, output: str = "actions") -> np.ndarray:
        """Output ``output`` (N, J) (``actions`` by default) for observations (N, obs_width) and
        reference frames (N,). A file whose batch dimension is fixed at 1 is run once per row."""
        obs = np.ascontiguousarray(obs, dtype=np.float32)
        ts = np.asarray(time_step, dtype=np.float32).reshape(-1, 1)
        feed = (lambda i, j: {"obs": obs[i:j]}) if self.is_library else \
            (lambda i, j: {"obs": obs[i:j], "time_step": ts[i:j]})  # a library file reads the reference from obs
        if self.batch is None or self.batch == obs.shape[0]:
            return self.session.run([output], feed(0, obs.shape[0]))[0].astype(float)
        return np.concatenate([self.session.run([output], feed(i, i + 1))[0]
                               for i in range(obs.shape[0])]).astype(float)

    def _reference_at(self, t: int) -> np.ndarray | None:
        """The reference outputs at frame ``t`` concatenated, or None where the file rejects ``t``."""
        feed = {"obs": np.zeros((1, self.obs_width), np.float32), "time_step": np.array([[t]], np.float32)}
        try:
            outs = self.session.run(list(REF_OUTPUTS), feed)
        except Exception:  # an unclamped Gather past the end of the baked table
            return None
        return np.concatenate([np.asarray(o, dtype=float).reshape(-1) for o in outs])

    def reference(self, max_frames: int = 1_000_000) -> PolicyReference:
        """The baked frames (cached): 0 .. metadata ``reference_frames`` − 1 when the file records
        its length (kfa exports); otherwise step ``time_step`` from 0 until the reference outputs stop
        changing (the file clamps the frame index at the end of its table) and return the frames seen."""
        if self._reference is not None:
            return self._reference
        if self.is_library:
            raise PolicyFileError(f"{self.path}: a policy over a motion library has no baked reference; give "
                                  "motion.path (the library, or one clip), or bake one clip with "
                                  "python -m kfa.export RUN --clip NAME")
        J = self.num_joints
        n = _json_meta(self.path, self.metadata, "reference_frames") if "reference_frames" in self.metadata else None
        if n is not None and (isinstance(n, bool) or not isinstance(n, int) or not 0 < n <= max_frames):
            raise PolicyFileError(f"{self.path}: metadata 'reference_frames' must be an integer in [1, {max_frames}]")
        frames = [self._reference_at(0)]
        if frames[0] is None:
            raise PolicyFileError(f"{self.path}: the reference outputs cannot be evaluated at time_step 0")
        if n is not None:
            frames += [self._reference_at(t) for t in range(1, n)]
            if any(f is None for f in frames):
                raise PolicyFileError(f"{self.path}: the reference outputs cannot be evaluated up to "
                                      f"reference_frames − 1 = {n - 1}")
        else:
            end = self._reference_at(max_frames)
            for t in range(1, max_frames + 1):
                f = self._reference_at(t)
                if f is None or (np.array_equal(f, frames[-1]) and (end is None or np.array_equal(f, end))):
                    break
                frames.append(f)
            else:
                raise PolicyFileError(f"{self.path}: the reference outputs still change after {max_frames} frames")
        a = np.stack(frames)
        if not np.isfinite(a).all():
            raise PolicyFileError(f"{self.path}: the baked reference contains NaN/Inf")
        self._reference = PolicyReference(
            fps=1.0 / self.control_dt, joint_pos=a[:, :J], joint_vel=a[:, J:2 * J], torso_pos=a[:, 2 * J:2 * J + 3],
            torso_quat=quat_normalize(xyzw_to_wxyz(a[:, 2 * J + 3:2 * J + 7])))
        return self._reference

    def robot_index(self, robot) -> np.ndarray:
        """(J,) index into the robot's joint order of each policy joint; every joint of either side
        must exist on the other."""
        lacking = [n for n in self.dof_names if n not in robot.joint_names]
        if lacking:
            raise PolicyFileError(f"{self.path}: dof_names {lacking} are not joints of robot {robot.cfg.name}")
        uncontrolled = [n for n in robot.joint_names if n not in self.dof_names]
        if uncontrolled:
            raise PolicyFileError(f"{self.path}: the policy does not control joints {uncontrolled} of robot {robot.cfg.name}")
        return np.array([robot.joint_names.index(n) for n in self.dof_names], dtype=int)

    def to_robot_order(self, robot, values: np.ndarray) -> np.ndarray:
        """Reorder policy-order values (..., J) to the robot's joint order."""
        out = np.empty_like(values)
        out[..., self.robot_index(robot)] = values
        return out


def _json_meta(path: Path, meta: dict[str, str], key: str) -> Any:
    if key not in meta:
        raise PolicyFileError(f"{path}: metadata {key!r} is missing (has {sorted(meta)})")
    try:
        return json.loads(meta[key])
    except json.JSONDecodeError as exc:
        raise PolicyFileError(f"{path}: metadata {key!r} is not valid JSON ({exc.msg})") from None


def _gains(path: Path, meta: dict[str, str], key: str, n: int) -> np.ndarray:
    v = _json_meta(path, meta, key)
    try:
        arr = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        arr = np.empty(0)
    if arr.shape != (n,) or not np.isfinite(arr).all() or (arr < 0).any():
        raise PolicyFileError(f"{path}: metadata {key!r} must be {n} finite non-negative numbers (one per dof_names entry)")
    return arr


def _shape(arg: Any) -> list[int | None]:
    return [d if isinstance(d, int) and d > 0 else None for d in (arg.shape or [])]


def _obs_layout_width(path: Path, meta: dict[str, str]) -> int | None:
    """Σ widths of metadata ``obs_layout`` (a kfa export), None where there is none."""
    if "obs_layout" not in meta:
        return None
    layout = _json_meta(path, meta, "obs_layout")
    ok = isinstance(layout, list) and layout and all(
        isinstance(e, list) and len(e) == 2 and isinstance(e[0], str) and isinstance(e[1], int)
        and not isinstance(e[1], bool) and e[1] > 0 for e in layout)
    if not ok or len({e[0] for e in layout}) != len(layout):
        raise PolicyFileError(f"{path}: metadata 'obs_layout' must be a non-empty list of distinct "
                              "[term name, width > 0]")
    return sum(e[1] for e in layout)


def _check_io(path: Path, session: Any, J: int, D: int, layout: bool = False, library: bool = False) -> int | None:
    """Check input/output names, types and shapes (``obs`` width ``D``; ``layout``: D comes from
    metadata obs_layout; ``library``: a kfa library export, input ``obs`` and output ``actions``
    only); return the fixed batch size (None: dynamic)."""
    ins = {a.name: a for a in session.get_inputs()}
    outs = {a.name: a for a in session.get_outputs()}
    inputs, outputs = (("obs",), ("actions",)) if library else (INPUTS, OUTPUTS)
    if sorted(ins) != sorted(inputs):
        raise PolicyFileError(f"{path}: inputs are {sorted(ins)}, expected {list(inputs)}"
                              + (" (a motion-library export: metadata 'kfa_library')" if library else ""))
    missing = [n for n in outputs if n not in outs]
    if missing:
        raise PolicyFileError(f"{path}: outputs {missing} are missing (has {sorted(outs)})")
    want = {"obs": D, "time_step": 1, "actions": J, "joint_pos": J, "joint_vel": J,
            "ref_pos_xyz": 3, "ref_quat_xyzw": 4}
    want = {k: v for k, v in want.items() if k in inputs or k in outputs}
    batches = set()
    for name, width in want.items():
        arg = ins.get(name) or outs[name]
        if arg.type != "tensor(float)":
            raise PolicyFileError(f"{path}: {name} has type {arg.type}, expected tensor(float)")
        shape = _shape(arg)
        if arg.shape is None or len(arg.shape) == 0:
            if name in ins:
                raise PolicyFileError(f"{path}: input {name} has no shape, expected (batch, {width})")
            continue
        if len(shape) != 2 or shape[1] not in (width, None) or (name in ins and shape[1] is None):
            why = " (the sum of metadata 'obs_layout' widths)" if name == "obs" and layout else ""
            raise PolicyFileError(f"{path}: {name} has shape {list(arg.shape)}, expected (batch, {width}){why}")
        if name in ins:
            batches.add(shape[0])
    fixed = {b for b in batches if b is not None}
    if fixed - {1}:
        raise PolicyFileError(f"{path}: inputs have batch size {sorted(fixed)}, expected 1 or dynamic")
    return 1 if fixed else None


def load_policy(path: str | Path) -> HolosomaPolicy:
    """Load and check a holosoma ONNX policy (CPU, one thread); raises PolicyFileError."""
    import onnxruntime as ort

    path = Path(path).expanduser()
    if not path.is_file():
        raise PolicyFileError(f"{path}: no such policy file")
    opts = ort.SessionOptions()
    opts.intra_op_num_threads = 1
    opts.inter_op_num_threads = 1
    opts.log_severity_level = 3
    try:
        session = ort.InferenceSession(str(path), opts, providers=["CPUExecutionProvider"])
    except Exception as exc:
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise PolicyFileError(f"{path}: not a loadable ONNX model ({first[:200]})") from None
    meta = dict(session.get_modelmeta().custom_metadata_map)
    names = _json_meta(path, meta, "dof_names")
    if not (isinstance(names, list) and names and all(isinstance(n, str) for n in names)) or len(set(names)) != len(names):
        raise PolicyFileError(f"{path}: metadata 'dof_names' must be a non-empty list of distinct joint names")
    J = len(names)
    kp = _gains(path, meta, "kp", J)
    kd = _gains(path, meta, "kd", J)
    exp = _json_meta(path, meta, "experiment_config")
    try:
        angles = exp["robot"]["init_state"]["default_joint_angles"]
        default = np.array([float(angles[n]) for n in names])
    except (KeyError, TypeError, ValueError) as exc:
        raise PolicyFileError(f"{path}: metadata 'experiment_config' lacks robot.init_state.default_joint_angles"
                              f" for every dof_names entry ({type(exc).__name__}: {exc})") from None
    layout_width = _obs_layout_width(path, meta)
    D = obs_dim(J) if layout_width is None else layout_width
    batch = _check_io(path, session, J, D, layout=layout_width is not None, library="kfa_library" in meta)
    try:
        sim = exp["simulator"]["config"]["sim"]
        control_dt = float(sim["control_decimation"]) / float(sim["fps"])
    except (KeyError, TypeError, ValueError, ZeroDivisionError):
        control_dt = 0.02
    clip = (exp.get("observation") or {}).get("clip_observations") if isinstance(exp, dict) else None
    return HolosomaPolicy(path=path, session=session, dof_names=list(names), kp=kp, kd=kd, default_joint_pos=default,
                          batch=batch, control_dt=control_dt, obs_clip=float(clip) if clip else None,
                          obs_width=D, experiment_config=exp, metadata=meta)


def _as_policy(policy: HolosomaPolicy | str | Path) -> HolosomaPolicy:
    return policy if isinstance(policy, HolosomaPolicy) else load_policy(policy)


def policy_robot(robot, policy: HolosomaPolicy, use_policy_gains: bool = True):
    """The robot to run ``policy`` on: a copy of ``robot`` with the policy's kp/kd if
    ``use_policy_gains`` (``robot`` itself is not changed). Warns (one line naming the joints and
    both values) where the policy's gains differ from the robot config's by more than 0.1 %."""
    idx = policy.robot_index(robot)
    kp = robot.kp.copy()
    kd = robot.kd.copy()
    kp[idx] = policy.kp
    kd[idx] = policy.kd
    diff = [j for j in range(robot.num_joints)
            if not (np.isclose(kp[j], robot.kp[j], rtol=GAIN_RTOL, atol=1e-9)
                    and np.isclose(kd[j], robot.kd[j], rtol=GAIN_RTOL, atol=1e-9))]
    if diff:
        pairs = ", ".join(f"{robot.joint_names[j]} kp {kp[j]:.4g}/{robot.kp[j]:.4g} kd {kd[j]:.4g}/{robot.kd[j]:.4g}"
                          for j in diff)
        using = "using the policy's (algo.use_policy_gains=true)" if use_policy_gains else \
            "using the robot config's (algo.use_policy_gains=false)"
        warnings.warn(f"{policy.path.name}: PD gains differ from robot config {robot.cfg.name} "
                      f"(policy/robot): {pairs}; {using}", stacklevel=2)
    if not use_policy_gains:
        return robot
    out = copy.copy(robot)
    out.model = copy.deepcopy(robot.model)
    out.kp, out.kd = kp, kd
    set_pd_gains(out.model, out.kp, out.kd, out.effort)
    return out


def extract_motion(policy: HolosomaPolicy | str | Path, robot) -> Motion:
    """The reference motion baked into ``policy`` as a kfa Motion in the robot's joint order.

    The file gives the torso (``robot.cfg.anchor_body``) pose and the joint angles; the root
    (pelvis) pose follows from forward kinematics on the robot's model:
    root = torso ⊗ (root→torso)⁻¹. ``meta["joint_vel"]`` holds the policy's reference joint
    velocities (T, J) rad/s, robot order.
    """
    policy = _as_policy(policy)
    ref = policy.reference()
    joint_pos = policy.to_robot_order(robot, ref.joint_pos)
    joint_vel = policy.to_robot_order(robot, ref.joint_vel)
    m = robot.model
    d = mujoco.MjData(m)
    root, anchor = robot.body_id(robot.cfg.root_body), robot.body_id(robot.cfg.anchor_body)
    T = ref.num_frames
    rel_pos = np.empty((T, 3))
    rel_quat = np.empty((T, 4))
    q = robot.default_qpos()
    for t in range(T):  # one mj_kinematics per frame, once per run
        q[robot.qpos_adr] = joint_pos[t]
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        rel_quat[t] = quat_mul(quat_conj(d.xquat[root]), d.xquat[anchor])
        rel_pos[t] = quat_apply_inv(d.xquat[root], d.xpos[anchor] - d.xpos[root])
    root_quat = quat_normalize(quat_mul(ref.torso_quat, quat_conj(rel_quat)))
    root_pos = ref.torso_pos - quat_apply(root_quat, rel_pos)
    return Motion(ref.fps, root_pos, root_quat, joint_pos, list(robot.joint_names),
                  source=f"{policy.path} (reference baked into the policy)", meta={"joint_vel": joint_vel})


def write_extracted_motion(policy_path: str | Path, out_path: str | Path, robot=None) -> Motion:
    """Extract the baked reference of ``policy_path`` and write it atomically as a GMR-qpos
    ``.npz`` (fps, qpos (T, 36) root xyz + wxyz + joints, joint_vel (policy's), joint_names,
    source). ``robot`` defaults to kfa's G1 config."""
    out_path = Path(out_path).expanduser()
    if out_path.suffix.lower() != ".npz":
        raise MotionFileError(f"{out_path}: the extracted motion is written as .npz; give a path ending in .npz")
    robot = robot if robot is not None else default_robot()
    motion = extract_motion(policy_path, robot)

    def write(tmp: Path) -> None:
        with open(tmp, "wb") as f:
            np.savez(f, fps=np.array(motion.fps), qpos=motion.qpos(), joint_vel=motion.meta["joint_vel"],
                     joint_names=np.array(motion.joint_names), source=np.array(motion.source))

    atomic_write(out_path, write)
    return motion


class HolosomaController:
    """kfa policy callable (env → actions (N, J) in kfa's action units) running a holosoma policy.

    Observations are built from ``env.state`` (world-frame body states, wxyz) and the policy's own
    baked reference at the env's frame within its clip (clamped to its last frame); the PD target
    policy default + a is converted to a_env = (policy default + a − robot default) / action_scale.
    """

    def __init__(self, policy: HolosomaPolicy, robot) -> None:
        self.policy = policy
        self.ref = policy.reference()
        self.idx = policy.robot_index(robot)  # robot joint of each policy joint
        self.default_robot_order = policy.to_robot_order(robot, policy.default_joint_pos)

    def observation(self, env) -> tuple[np.ndarray, np.ndarray]:
        """(N, 5J+9) float32 observations and the (N,) reference frames fed as ``time_step``."""
        s, ref, idx = env.state, self.ref, self.idx
        t = np.clip(s.time_idx - env.ref.clip_start[s.clip], 0, ref.num_frames - 1)  # the frame within its clip
        last = (env.action_scale * s.action + env.robot.default_joint_pos - self.default_robot_order)[:, idx]
        last = np.where((s.episode_step == 0)[:, None], 0.0, last)
        ang_vel_b = quat_apply_inv(s.body_quat_w[:, s.root], s.body_ang_vel_w[:, s.root])
        rel = quat_mul(quat_conj(s.body_quat_w[:, s.anchor]), ref.torso_quat[t])
        obs = np.concatenate([last, ang_vel_b, s.joint_pos[:, idx] - self.policy.default_joint_pos,
                              s.joint_vel[:, idx], ref.joint_pos[t], ref.joint_vel[t], mat_first_two_columns(rel)],
                             axis=1)
        if self.policy.obs_clip is not None:
            obs = np.clip(obs, -self.policy.obs_clip, self.policy.obs_clip)
        return obs.astype(np.float32), t

    def __call__(self, env) -> np.ndarray:
        obs, t = self.observation(env)
        target = self.default_robot_order.copy() + np.zeros((env.num_envs, 1))
        target[:, self.idx] += self.policy.run(obs, t)
        return (target - env.robot.default_joint_pos) / env.action_scale
