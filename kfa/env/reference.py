"""The reference motion at control rate, with body states for the tracked bodies (world frame).

A motion library (kfa.motion.library) is one reference store: its clips' frames one after another,
with each clip's first frame (``clip_start``) and frame count (``clip_frames``). A frame index
``t`` into the arrays is global; clip ``c`` owns frames ``clip_start[c] .. clip_start[c] +
clip_frames[c] - 1``. A single clip is the library of one clip, starting at 0.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from kfa.geometry import quat_apply_inv
from kfa.motion.kinematics import forward_kinematics
from kfa.motion.motion import Motion


@dataclass
class Reference:
    """Arrays indexed by frame t (control steps). Bodies are the robot's tracked bodies.

    joint_pos/joint_vel: (T, J) rad, rad/s; body_pos: (T, B, 3) m; body_quat: (T, B, 4) wxyz;
    body_lin_vel/body_ang_vel: (T, B, 3) world frame; root_pos (T, 3), root_quat (T, 4),
    root_lin_vel (T, 3) world, root_ang_vel_b (T, 3) in the root frame (MuJoCo free-joint qvel).
    """

    snapshot = False  # fixed once built: not part of an env's resumable state (kfa.env.snapshot)

    motion: Motion
    joint_pos: np.ndarray
    joint_vel: np.ndarray
    body_pos: np.ndarray
    body_quat: np.ndarray
    body_lin_vel: np.ndarray
    body_ang_vel: np.ndarray
    root_pos: np.ndarray
    root_quat: np.ndarray
    root_lin_vel: np.ndarray
    root_ang_vel_b: np.ndarray
    clip_start: np.ndarray = field(default=None)  # (K,) int: each clip's first frame
    clip_frames: np.ndarray = field(default=None)  # (K,) int: each clip's frame count
    clip_names: list[str] = field(default_factory=list)
    clip_weights: np.ndarray = field(default=None)  # (K,) the manifest's weights (1 without one)

    def __post_init__(self) -> None:
        if self.clip_start is None:
            self.clip_start = np.zeros(1, dtype=int)
            self.clip_frames = np.array([self.num_frames])
            self.clip_names = self.clip_names or [str(self.motion.source)]
        if self.clip_weights is None:
            self.clip_weights = np.ones(len(self.clip_start))

    @property
    def num_frames(self) -> int:
        return self.joint_pos.shape[0]

    @property
    def num_clips(self) -> int:
        return len(self.clip_start)

    @property
    def clip_last(self) -> np.ndarray:
        """(K,) each clip's last global frame."""
        return self.clip_start + self.clip_frames - 1

    def clip_of(self, frames: np.ndarray) -> np.ndarray:
        """The clip index of each global frame."""
        return np.searchsorted(self.clip_start, np.asarray(frames, dtype=int), side="right") - 1

    def clip(self, c: int) -> "Reference":
        """Clip ``c`` of the store as a reference of its own: views of its frames, local frame
        indices, the same values as building that clip alone."""
        a, n = int(self.clip_start[c]), int(self.clip_frames[c])
        m = self.motion
        motion = replace(m, root_pos=m.root_pos[a:a + n], root_quat=m.root_quat[a:a + n],
                         joint_pos=m.joint_pos[a:a + n], source=self.clip_names[c], meta={})
        return Reference(motion=motion, **{k: getattr(self, k)[a:a + n] for k in ARRAYS},
                         clip_names=[self.clip_names[c]], clip_weights=self.clip_weights[c:c + 1].copy())

    def nbytes(self) -> int:
        """Bytes held by the per-frame arrays (the motion's own arrays included)."""
        arrays = [getattr(self, k) for k in ARRAYS] + [self.motion.root_pos, self.motion.root_quat, self.motion.joint_pos]
        return int(sum(a.nbytes for a in {id(a): a for a in arrays}.values()))

    def qpos(self, robot) -> np.ndarray:
        """(T, nq) MuJoCo qpos of the reference on ``robot`` (free joint, then the joints)."""
        q = np.zeros((self.num_frames, robot.model.nq))
        q[:, 0:3] = self.root_pos
        q[:, 3:7] = self.root_quat
        q[:, robot.qpos_adr] = self.joint_pos
        return q

    @classmethod
    def build(cls, robot, motion: Motion, control_dt: float) -> "Reference":
        """Reorder to the robot, resample to 1/control_dt and run FK once for the whole clip.
        Joint velocities are the motion's recorded ones where it carries them for exactly these
        frames (``meta["joint_vel"]``, e.g. a reference baked into a released policy, whose
        default-pose padding interpolates velocities too), else central finite differences."""
        recorded = recorded_joint_vel(robot, motion, control_dt)
        motion = motion.reorder(robot.joint_names).resample(1.0 / control_dt)
        fk = forward_kinematics(robot, motion)
        ids = robot.body_ids(robot.cfg.tracked_bodies)
        root = robot.body_id(robot.cfg.root_body)
        return cls(
            motion=motion,
            joint_pos=motion.joint_pos,
            joint_vel=fk.joint_vel if recorded is None else recorded,
            body_pos=fk.pos[:, ids],
            body_quat=fk.quat[:, ids],
            body_lin_vel=fk.lin_vel[:, ids],
            body_ang_vel=fk.ang_vel[:, ids],
            root_pos=motion.root_pos,
            root_quat=motion.root_quat,
            root_lin_vel=fk.lin_vel[:, root],
            root_ang_vel_b=quat_apply_inv(motion.root_quat, fk.ang_vel[:, root]),
        )


    @classmethod
    def build_library(cls, robot, library, control_dt: float) -> "Reference":
        """One reference store of every clip of ``library`` (kfa.motion.library.MotionLibrary),
        each built as :meth:`build` and copied into preallocated arrays (peak memory: the store
        plus one clip); a library of one clip is exactly ``build`` of that clip."""
        if library.num_clips == 1:
            ref = cls.build(robot, library.clips[0], control_dt)
            ref.clip_names, ref.clip_weights = list(library.names), np.asarray(library.weights, dtype=float)
            return ref
        fps = 1.0 / control_dt
        frames = np.array([m.num_frames if abs(m.fps - fps) < 1e-9 else int(np.floor(m.duration * fps + 1e-9)) + 1
                           for m in library.clips])
        starts = np.concatenate([[0], np.cumsum(frames)[:-1]]).astype(int)
        store: dict[str, np.ndarray] = {}
        for c, m in enumerate(library.clips):
            part = cls.build(robot, m, control_dt)
            if part.num_frames != frames[c]:
                raise ValueError(f"{m.source}: {part.num_frames} frames at {fps:g} fps, expected {frames[c]}")
            for k in ARRAYS:
                a = getattr(part, k)
                if k not in store:
                    store[k] = np.empty((int(frames.sum()), *a.shape[1:]), dtype=a.dtype)
                store[k][starts[c]:starts[c] + frames[c]] = a
        first = library.clips[0]
        motion = replace(first, fps=fps, root_pos=store["root_pos"], root_quat=store["root_quat"],
                         joint_pos=store["joint_pos"], joint_names=list(robot.joint_names), source=str(library.source),
                         meta={"clips": list(library.names)})
        return cls(motion=motion, **store, clip_start=starts, clip_frames=frames, clip_names=list(library.names),
                   clip_weights=np.asarray(library.weights, dtype=float))


ARRAYS = ("joint_pos", "joint_vel", "body_pos", "body_quat", "body_lin_vel", "body_ang_vel", "root_pos", "root_quat",
          "root_lin_vel", "root_ang_vel_b")


def recorded_joint_vel(robot, motion: Motion, control_dt: float) -> np.ndarray | None:
    """``motion.meta["joint_vel"]`` (T, J) rad/s when it is in the robot's joint order, one row per
    frame, at the control rate; None otherwise (resampling or padding would invalidate it)."""
    vel = motion.meta.get("joint_vel")
    if vel is None or list(motion.joint_names) != list(robot.joint_names) or abs(motion.fps * control_dt - 1.0) > 1e-9:
        return None
    vel = np.asarray(vel, dtype=float)
    return vel if vel.shape == motion.joint_pos.shape and np.isfinite(vel).all() else None
