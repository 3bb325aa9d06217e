"""GMR qpos ``.npz`` (KungFuAthlete ``org_smoothed/``): ``fps`` and ``qpos`` (T, 7+J) = root xyz,
root quaternion wxyz, joint angles. Joint names from ``joint_names`` if present, else G1 order."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from kfa.errors import MotionFileError
from kfa.motion.convention import G1_JOINT_ORDER, resolve_root_convention
from kfa.motion.io import read_npz, require, scalar_fps
from kfa.motion.motion import Motion
from kfa.registry import register


@register("motion_format", "gmr_qpos")
class GmrQpos:
    suffixes = (".npz",)
    signature = "fps + qpos (T, 7+J)"

    @staticmethod
    def detect(arrays: dict) -> bool:
        return "qpos" in arrays and "body_pos_w" not in arrays

    @staticmethod
    def load(path: Path, robot=None) -> Motion:
        a = read_npz(path)
        require(a, ["fps", "qpos"], path)
        qpos = np.asarray(a["qpos"], dtype=float)
        names = [str(n) for n in a["joint_names"]] if "joint_names" in a else None
        if qpos.ndim != 2:
            raise MotionFileError(f"{path}: qpos has shape {qpos.shape}, expected (T, 7+J)")
        J = qpos.shape[1] - 7
        if names is None:
            if J != len(G1_JOINT_ORDER):
                raise MotionFileError(f"{path}: qpos has {qpos.shape[1]} columns, expected 7 + {len(G1_JOINT_ORDER)} (G1 order, no joint_names)")
            names = list(G1_JOINT_ORDER)
        if J != len(names):
            raise MotionFileError(f"{path}: qpos has {J} joint columns but joint_names has {len(names)}")
        m = Motion(scalar_fps(a["fps"], path), qpos[:, :3], qpos[:, 3:7], qpos[:, 7:], names, source=str(path))
        return resolve_root_convention(robot, m, "wxyz")

    @staticmethod
    def save(motion: Motion, path: Path, robot=None) -> None:
        np.savez(path, fps=np.array(motion.fps), qpos=motion.qpos(), joint_vel=motion.joint_vel(),
                 joint_names=np.array(motion.joint_names))
