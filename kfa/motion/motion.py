"""kfa's canonical motion: fps, root pose (world, wxyz) and joint angles by name."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from kfa.errors import MotionFileError
from kfa.geometry import quat_normalize, slerp


@dataclass
class Motion:
    """A reference motion.

    fps: frames per second (> 0). root_pos: (T, 3) m, world frame. root_quat: (T, 4) wxyz, world
    frame. joint_pos: (T, J) rad, columns ordered as ``joint_names``. ``source`` names the file.
    """

    snapshot = False  # fixed once built: not part of an env's resumable state (kfa.env.snapshot)

    fps: float
    root_pos: np.ndarray
    root_quat: np.ndarray
    joint_pos: np.ndarray
    joint_names: list[str]
    source: str = "<memory>"
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.validate()

    @property
    def num_frames(self) -> int:
        return int(self.root_pos.shape[0])

    @property
    def duration(self) -> float:
        return (self.num_frames - 1) / self.fps

    def validate(self, min_frames: int = 2) -> None:
        src = self.source
        if not np.isfinite(self.fps) or self.fps <= 0:
            raise MotionFileError(f"{src}: fps must be > 0, got {self.fps}")
        T = self.root_pos.shape[0] if self.root_pos.ndim == 2 else -1
        for name, arr, width in (("root_pos", self.root_pos, 3), ("root_quat", self.root_quat, 4),
                                 ("joint_pos", self.joint_pos, len(self.joint_names))):
            if arr.ndim != 2 or arr.shape[1] != width or arr.shape[0] != T:
                raise MotionFileError(f"{src}: {name} has shape {arr.shape}, expected ({T}, {width})")
            if not np.all(np.isfinite(arr)):
                bad = int(np.argwhere(~np.isfinite(arr))[0, 0])
                raise MotionFileError(f"{src}: {name} contains NaN/Inf (first at frame {bad})")
        if T < min_frames:
            raise MotionFileError(f"{src}: {T} frame(s), at least {min_frames} expected")
        if len(set(self.joint_names)) != len(self.joint_names):
            raise MotionFileError(f"{src}: duplicate joint names")
        norms = np.linalg.norm(self.root_quat, axis=1)
        if np.any(np.abs(norms - 1.0) > 1e-2):
            bad = int(np.argmax(np.abs(norms - 1.0)))
            raise MotionFileError(f"{src}: root quaternion at frame {bad} has norm {norms[bad]:.4f}, expected unit length")
        self.root_quat = quat_normalize(self.root_quat)

    def reorder(self, joint_names: list[str]) -> "Motion":
        """Columns in the order of ``joint_names``; every name must be present in the motion."""
        idx = {n: i for i, n in enumerate(self.joint_names)}
        missing = [n for n in joint_names if n not in idx]
        extra = [n for n in self.joint_names if n not in set(joint_names)]
        if missing:
            raise MotionFileError(f"{self.source}: missing joints {missing}" + (f" (unknown to the robot: {extra})" if extra else ""))
        if extra:
            raise MotionFileError(f"{self.source}: joints unknown to the robot: {extra}")
        cols = [idx[n] for n in joint_names]
        return replace(self, joint_pos=self.joint_pos[:, cols], joint_names=list(joint_names))

    def resample(self, fps: float) -> "Motion":
        """Resample to ``fps``: lerp for positions and angles, slerp for the root orientation."""
        if fps <= 0:
            raise MotionFileError(f"{self.source}: target fps must be > 0, got {fps}")
        if abs(fps - self.fps) < 1e-9:
            return self
        n = int(np.floor(self.duration * fps + 1e-9)) + 1
        t = np.arange(n) / fps * self.fps  # fractional source frame
        i0 = np.clip(np.floor(t).astype(int), 0, self.num_frames - 1)
        i1 = np.clip(i0 + 1, 0, self.num_frames - 1)
        a = t - i0
        lerp = lambda x: x[i0] + (x[i1] - x[i0]) * a[:, None]  # noqa: E731
        return replace(
            self,
            fps=float(fps),
            root_pos=lerp(self.root_pos),
            root_quat=slerp(self.root_quat[i0], self.root_quat[i1], a),
            joint_pos=lerp(self.joint_pos),
        )

    def qpos(self) -> np.ndarray:
        """(T, 7 + J): root xyz, root quaternion wxyz, joints (MuJoCo free-joint layout)."""
        return np.concatenate([self.root_pos, self.root_quat, self.joint_pos], axis=1)

    def joint_vel(self) -> np.ndarray:
        """(T, J) rad/s by central finite differences."""
        return np.gradient(self.joint_pos, 1.0 / self.fps, axis=0)
