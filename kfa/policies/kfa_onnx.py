"""kfa's own ``policy.onnx`` files (kfa.training.export) run back inside kfa.

Such a file has metadata ``obs_layout`` ([[term, width], ...] of observation group ``policy``)
and ``kfa_config`` (the resolved training config). The observation is rebuilt with kfa's own
observation terms: each layout entry's term config (plugin ``type`` and parameters) comes from
``kfa_config.observation.groups.policy.terms``, or, without it, the entry's name is the plugin.
No observation noise (evaluation). Reference motion for ``motion.path: null``:
:func:`recorded_motion`.
"""

from __future__ import annotations

import copy
import json
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from kfa.env.terms import ObservationManager
from kfa.errors import KfaError
from kfa.files import file_sha256
from kfa.motion.default_motion import SHIPPED
from kfa.motion.io import load_motion
from kfa.motion.library import load_library
from kfa.motion.padding import pad_default_pose
from kfa.policies.holosoma_onnx import HolosomaPolicy, PolicyFileError, extract_motion

KFA_ACTIONS = "kfa_actions"  # kfa.training.export's extra output: actions in the training env's units


def _meta(policy: HolosomaPolicy, key: str, default: Any = None) -> Any:
    raw = policy.metadata.get(key)
    if raw is None:
        return default
    try:
        return json.loads(raw)
    except json.JSONDecodeError as exc:
        raise PolicyFileError(f"{policy.path}: metadata {key!r} is not valid JSON ({exc.msg})") from None


def is_kfa_export(policy: HolosomaPolicy) -> bool:
    """True for files written by kfa.training.export (they carry ``obs_layout``)."""
    return policy.obs_layout is not None


def recorded_motion(policy: HolosomaPolicy, robot):
    """(Motion, description) to evaluate ``policy`` against when ``motion.path`` is null: the
    motion file recorded at export (metadata ``kfa_motion``; path null = kfa's shipped default
    motion) when it is here, warning if its sha256 changed (a library export: its folder or
    manifest, as a MotionLibrary), each clip with the training's default-pose padding
    (``kfa_config.motion.*_default_pose_s``); otherwise the reference baked into the file (padded
    already), with a warning naming the missing file."""
    rec = _meta(policy, "kfa_motion") or {}
    path = Path(rec["path"]) if rec.get("path") else SHIPPED
    motion_cfg = (_meta(policy, "kfa_config") or {}).get("motion") or {}
    pads = float(motion_cfg.get("prepend_default_pose_s") or 0.0), float(motion_cfg.get("append_default_pose_s") or 0.0)
    pad = (lambda m: pad_default_pose(m, robot, *pads)) if any(pads) else (lambda m: m)
    if policy.is_library and path.exists():  # the folder or manifest of the library it was trained on
        library = load_library(path, robot, fmt=rec.get("format") or "auto", tags=motion_cfg.get("tags") or (),
                               skip_bad=bool(motion_cfg.get("skip_bad")))
        library.clips = [pad(m) for m in library.clips]
        return library, f"the motion library recorded in the policy ({path})"
    if path.is_file():
        digest = file_sha256(path)
        if rec.get("sha256") and digest != rec["sha256"]:
            warnings.warn(f"{policy.path.name}: the motion it was trained on, {path}, has changed since export "
                          "(sha256 differs); evaluating against the file as it is now", stacklevel=2)
        padded = f", {pads[0]:g} s + {pads[1]:g} s of default-pose padding" if any(pads) else ""
        return pad(load_motion(path, robot, fmt=rec.get("format") or "auto")), \
            f"the motion recorded in the policy ({path}{padded})"
    ref = policy.reference()
    warnings.warn(f"{policy.path.name}: the motion it was trained on, {path}, is not here; evaluating against "
                  f"the reference baked into the policy ({ref.num_frames} frames at {ref.fps:g} fps); "
                  "give motion.path to choose another", stacklevel=2)
    return extract_motion(policy, robot), "baked into the policy (recorded motion file missing)"


class KfaController:
    """kfa policy callable (env → actions (N, J) in the env's action units) for a kfa export.

    The training env's units (the file's ``action_scale`` and ``default_joint_pos``) are converted
    to the run env's where they differ; where they agree the numbers pass through unchanged.
    """

    def __init__(self, policy: HolosomaPolicy, robot) -> None:
        self.policy = policy
        self.layout = policy.obs_layout
        if list(policy.dof_names) != list(robot.joint_names):
            raise PolicyFileError(f"{policy.path}: dof_names are not robot {robot.cfg.name}'s joints in its order")
        J = policy.num_joints
        self.scale = np.asarray(_meta(policy, "action_scale", [1.0] * J), dtype=float)
        self.default = np.asarray(_meta(policy, "default_joint_pos", policy.default_joint_pos.tolist()), dtype=float)
        if self.scale.shape != (J,) or self.default.shape != (J,) or not (np.isfinite(self.scale).all()
                                                                          and (self.scale != 0).all()):
            raise PolicyFileError(f"{policy.path}: metadata 'action_scale' and 'default_joint_pos' must be {J} "
                                  "finite numbers each (action_scale non-zero)")
        self.output = KFA_ACTIONS if KFA_ACTIONS in {o.name for o in policy.session.get_outputs()} else "actions"
        cfg = _meta(policy, "kfa_config") or {}
        recorded = (((cfg.get("observation") or {}).get("groups") or {}).get("policy") or {}).get("terms") or {}
        terms = {}
        for name, _ in self.layout:
            body = recorded.get(name)
            terms[name] = {k: v for k, v in (body or {}).items() if k != "noise"} if body is not None else {}
        try:
            self.obs = ObservationManager.from_config({"groups": {"policy": {"terms": terms}}}, np.random.default_rng(0))
        except KfaError as exc:
            raise PolicyFileError(f"{policy.path}: metadata 'obs_layout': {exc}") from None

    def _state(self, env):
        """env.state, or a shallow copy with actions and default pose in the training env's units."""
        s = env.state
        if np.array_equal(env.action_scale, self.scale) and np.array_equal(env.robot.default_joint_pos, self.default):
            return s
        view = copy.copy(s)
        offset = env.robot.default_joint_pos - self.default
        fresh = (s.episode_step == 0)[:, None]
        for key in ("action", "prev_action", "prev_prev_action"):
            setattr(view, key, np.where(fresh, 0.0, (env.action_scale * getattr(s, key) + offset) / self.scale))
        view.default_joint_pos = self.default
        return view

    def observation(self, env) -> np.ndarray:
        """(N, D) float32: the file's observation layout, computed with kfa's terms; a term whose
        width disagrees with the layout is a PolicyFileError naming the file."""
        try:
            obs = self.obs.compute(self._state(env), noise=False)["policy"]
        except KfaError as exc:
            raise PolicyFileError(f"{self.policy.path}: observation from metadata 'obs_layout': {exc}") from None
        got = self.obs.layout("policy")
        if got != self.layout:
            bad = next((f"term {n!r} is {w} wide here, obs_layout says {lw}"
                        for (n, w), (_, lw) in zip(got, self.layout) if w != lw), f"layout {got} here")
            raise PolicyFileError(f"{self.policy.path}: metadata 'obs_layout' disagrees with kfa's terms: {bad}")
        return obs

    def __call__(self, env) -> np.ndarray:
        obs = self.observation(env)
        a = self.policy.run(obs, env.state.time_idx - env.ref.clip_start[env.state.clip], self.output)
        if self.output == "actions":  # PD offset (rad) → the training env's units
            a = a / self.scale
        if np.array_equal(env.action_scale, self.scale) and np.array_equal(env.robot.default_joint_pos, self.default):
            return a
        return (self.default + self.scale * a - env.robot.default_joint_pos) / env.action_scale
