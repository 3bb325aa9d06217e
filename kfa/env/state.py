"""The shared per-step state that every reward, termination and observation term reads.

Computed once per control step (mjlab's MotionCommand idea). Arrays are numpy on the CPU MuJoCo
backend and torch tensors on the MuJoCo Warp backend's device (terms use their array namespace,
:mod:`kfa.xp`); leading axis = environment. Frames: ``*_w`` world; quaternions wxyz. Body axis B = the robot's tracked bodies
(``robot.tracked_bodies``), in that order; ``body_index(names)`` maps names to that axis.

Recovery (method.md §2): ``recovery_episode`` marks episodes that started from a fallen state;
``shoulder_gap`` = mean reference shoulder height − mean robot shoulder height (m, > 0: the robot is
lower); ``recovering`` is the per-step indicator 1_rc = |shoulder_gap| > ``shoulder_threshold``
(τ_h). Reward terms can be gated by :data:`GATES` (see :meth:`TrackingState.gate`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from kfa.errors import ConfigError
from kfa.geometry import quat_apply, quat_conj, quat_mul, yaw_quat
from kfa.robot import match_joints
from kfa.xp import asarray_like, namespace

GATES = ("always", "recovering", "upright", "below_reference", "stood")
"""Reward gates: every step; only while 1_rc; only while 1_rc is clear (the shoulders within τ_h of
the reference height: not fallen); only while the shoulders are more than ε below the reference
(shoulder_gap > ε, "before stand"); only once they are at most ε below it (shoulder_gap ≤ ε, "after
stand"). ε is the term's ``stand_epsilon``, else the state's (``recovery.stand_epsilon``)."""


@dataclass(eq=False)
class TrackingState:
    dt: float
    body_names: tuple[str, ...]
    joint_names: tuple[str, ...]
    contact_body_names: tuple[str, ...]
    feet_bodies: tuple[str, ...]  # robot.feet_bodies: default for foot-related terms
    hand_bodies: tuple[str, ...]  # robot.hand_bodies
    anchor: int  # index of the anchor body on the B axis
    root: int  # index of the root body (pelvis) on the B axis
    default_joint_pos: np.ndarray  # (J,)
    joint_limits: np.ndarray  # (J, 2)
    shoulder_bodies: tuple[str, ...] = ()  # robot.shoulder_bodies (on the B axis)
    shoulder_threshold: float = 0.5  # τ_h (m): 1_rc = |shoulder_gap| > τ_h
    stand_epsilon: float = 0.1  # ε (m) of the below_reference / stood gates of terms that set none
    # robot
    joint_pos: np.ndarray = field(default=None)  # (N, J)
    joint_vel: np.ndarray = field(default=None)
    body_pos_w: np.ndarray = field(default=None)  # (N, B, 3)
    body_quat_w: np.ndarray = field(default=None)  # (N, B, 4)
    body_lin_vel_w: np.ndarray = field(default=None)
    body_ang_vel_w: np.ndarray = field(default=None)
    contact_force_w: np.ndarray = field(default=None)  # (N, C, 3) net contact force per body
    com_w: np.ndarray = field(default=None)  # (N, 3) whole-robot centre of mass
    prev_body_pos_w: np.ndarray = field(default=None)  # (N, B, 3) one control step earlier
    prev_com_w: np.ndarray = field(default=None)  # (N, 3) one control step earlier
    # reference at the current frame of each environment
    time_idx: np.ndarray = field(default=None)  # (N,) int: global frame of the reference store (kfa.env.reference)
    clip: np.ndarray = field(default=None)  # (N,) int: the library clip of that frame (0 for a single clip)
    ref_joint_pos: np.ndarray = field(default=None)
    ref_joint_vel: np.ndarray = field(default=None)
    ref_body_pos_w: np.ndarray = field(default=None)
    ref_body_quat_w: np.ndarray = field(default=None)
    ref_body_lin_vel_w: np.ndarray = field(default=None)
    ref_body_ang_vel_w: np.ndarray = field(default=None)
    # reference bodies re-anchored to the robot (robot anchor xy and yaw, reference z)
    ref_body_pos_rel: np.ndarray = field(default=None)
    ref_body_quat_rel: np.ndarray = field(default=None)
    # actions (policy units)
    action: np.ndarray = field(default=None)  # (N, J)
    prev_action: np.ndarray = field(default=None)
    prev_prev_action: np.ndarray = field(default=None)
    episode_step: np.ndarray = field(default=None)  # (N,) int
    # recovery
    recovery_episode: np.ndarray = field(default=None)  # (N,) bool: this episode started fallen
    shoulder_gap: np.ndarray = field(default=None)  # (N,) m, reference minus robot
    recovering: np.ndarray = field(default=None)  # (N,) bool, 1_rc
    _index_cache: dict = field(default_factory=dict, repr=False)

    @property
    def num_envs(self) -> int:
        return self.joint_pos.shape[0]

    def map_arrays(self, fn) -> "TrackingState":
        """A copy whose numpy fields (per-env arrays and the constants ``default_joint_pos``,
        ``joint_limits``) are ``fn(array)``: e.g. torch tensors on a device, for the Warp backend."""
        out = dataclasses.replace(self, _index_cache={})
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, np.ndarray):
                setattr(out, f.name, fn(v))
        return out

    def cached(self, key: tuple, make):
        """``make()``, computed once per state for ``key`` (constants a term derives from names)."""
        if key not in self._index_cache:
            self._index_cache[key] = make()
        return self._index_cache[key]

    def _lookup(self, kind: str, names: tuple[str, ...]) -> np.ndarray:
        key = (kind, names)
        if key not in self._index_cache:
            self._index_cache[key] = self._resolve(kind, names)
        like = self.joint_pos
        if like is None or isinstance(like, np.ndarray):
            return self._index_cache[key]
        xkey = (kind, names, "xp")  # the same indices on the state's device
        if xkey not in self._index_cache:
            self._index_cache[xkey] = asarray_like(self._index_cache[key], like)
        return self._index_cache[xkey]

    def _resolve(self, kind: str, names: tuple[str, ...]) -> np.ndarray:
        if kind == "joint":
            return match_joints(self.joint_names, names, "joints")
        pool = self.body_names if kind == "body" else self.contact_body_names
        missing = [n for n in names if n not in pool]
        if missing:
            what = "are not tracked; tracked" if kind == "body" else "have no collision geometry; with geometry"
            raise ConfigError(f"bodies {missing} {what}: {list(pool)}")
        return np.array([pool.index(n) for n in names], dtype=int)

    def body_index(self, names) -> np.ndarray:
        """Indices on the tracked-body axis of ``names``."""
        return self._lookup("body", tuple(names))

    def contact_index(self, names) -> np.ndarray:
        """Indices on the contact-force axis of ``names``."""
        return self._lookup("contact", tuple(names))

    def joint_index(self, patterns) -> np.ndarray:
        """Sorted joint indices matching any of the regular expressions ``patterns``."""
        return self._lookup("joint", tuple(patterns))

    def gate(self, name: str, stand_epsilon: float | None = None) -> np.ndarray:
        """(N,) float mask of the reward gate ``name`` (one of :data:`GATES`); ``stand_epsilon`` (m)
        is ε of ``below_reference`` and ``stood`` (None: the state's)."""
        xp, gap = namespace(self.shoulder_gap), self.shoulder_gap
        eps = self.stand_epsilon if stand_epsilon is None else float(stand_epsilon)
        if name == "always":
            return xp.ones_like(gap)
        if name == "recovering":
            return xp.astype(self.recovering, gap.dtype)
        if name == "upright":
            return xp.astype(~self.recovering, gap.dtype)
        if name == "below_reference":
            return xp.astype(gap > eps, gap.dtype)
        if name == "stood":
            return xp.astype(gap <= eps, gap.dtype)
        raise ConfigError(f"unknown gate {name!r}; expected one of {list(GATES)}")

    def update_recovery(self, ids: np.ndarray | None = None) -> None:
        """Shoulder-height gap and 1_rc from the current robot and reference bodies."""
        sh = self.body_index(self.shoulder_bodies)
        sel = slice(None) if ids is None else ids
        xp = namespace(self.body_pos_w)
        gap = xp.mean(self.ref_body_pos_w[sel][:, sh, 2], axis=-1) - xp.mean(self.body_pos_w[sel][:, sh, 2], axis=-1)
        if ids is None:
            self.shoulder_gap = gap
            self.recovering = xp.abs(gap) > self.shoulder_threshold
        else:
            self.shoulder_gap[ids] = gap
            self.recovering[ids] = xp.abs(gap) > self.shoulder_threshold

    def update_relative(self, ids: np.ndarray | None = None) -> None:
        """Re-anchor the reference bodies to the robot anchor (BeyondMimic's relative frame): rotate
        the reference about z by the heading of q_anchor·q̂_anchor⁻¹ and place its anchor at the
        robot anchor's xy with the reference's z. ``ids`` updates only those environments."""
        rel_pos, rel_quat = relative_reference(self.body_pos_w if ids is None else self.body_pos_w[ids],
                                               self.body_quat_w if ids is None else self.body_quat_w[ids],
                                               self.ref_body_pos_w if ids is None else self.ref_body_pos_w[ids],
                                               self.ref_body_quat_w if ids is None else self.ref_body_quat_w[ids],
                                               self.anchor)
        if ids is None:
            self.ref_body_pos_rel, self.ref_body_quat_rel = rel_pos, rel_quat
        else:
            self.ref_body_pos_rel[ids], self.ref_body_quat_rel[ids] = rel_pos, rel_quat


def relative_reference(pos: np.ndarray, quat: np.ndarray, ref_pos: np.ndarray, ref_quat: np.ndarray,
                       anchor: int) -> tuple[np.ndarray, np.ndarray]:
    """(N, B, 3), (N, B, 4): reference bodies re-anchored to the robot anchor (see update_relative)."""
    xp = namespace(pos)
    ref_anchor_pos = ref_pos[:, anchor]
    delta_quat = yaw_quat(quat_mul(quat[:, anchor], quat_conj(ref_quat[:, anchor])))
    delta_pos = xp.concat([pos[:, anchor, :2], ref_anchor_pos[:, 2:3]], axis=-1)
    dq = xp.broadcast_to(delta_quat[:, None, :], tuple(ref_quat.shape))
    return delta_pos[:, None, :] + quat_apply(dq, ref_pos - ref_anchor_pos[:, None, :]), quat_mul(dq, ref_quat)
