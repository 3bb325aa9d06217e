"""LAFAN1-retargeted G1 CSV (BeyondMimic's input): one row per frame at 30 fps, columns root xyz,
root quaternion **xyzw**, 29 joint angles in G1 order. No header."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from kfa.errors import MotionFileError, missing_file
from kfa.motion.convention import G1_JOINT_ORDER, resolve_root_convention, wxyz_to_xyzw, xyzw_to_wxyz
from kfa.motion.motion import Motion
from kfa.registry import register

LAFAN_FPS = 30.0


@register("motion_format", "lafan_csv")
class LafanCsv:
    suffixes = (".csv",)
    written_fps = LAFAN_FPS  # every clip is written at 30 fps (resampled)
    signature = "rows of root xyz, quat xyzw, 29 joints"

    @staticmethod
    def detect(arrays: dict) -> bool:
        return True

    @staticmethod
    def load(path: Path, robot=None) -> Motion:
        if not path.is_file():
            raise MotionFileError(missing_file(path, "motion file"))
        try:
            data = np.loadtxt(path, delimiter=",", ndmin=2)
        except ValueError as exc:
            raise MotionFileError(f"{path}: not a numeric CSV ({exc})".replace("\n", " ")) from None
        width = 7 + len(G1_JOINT_ORDER)
        if data.shape[1] != width:
            raise MotionFileError(f"{path}: {data.shape[1]} columns, expected {width} (root xyz, quat xyzw, 29 joints)")
        m = Motion(LAFAN_FPS, data[:, :3], xyzw_to_wxyz(data[:, 3:7]), data[:, 7:], list(G1_JOINT_ORDER), source=str(path))
        return resolve_root_convention(robot, m, "xyzw")

    @staticmethod
    def save(motion: Motion, path: Path, robot=None) -> None:
        motion = motion.reorder(G1_JOINT_ORDER)
        if abs(motion.fps - LAFAN_FPS) > 1e-9:
            motion = motion.resample(LAFAN_FPS)
        rows = np.concatenate([motion.root_pos, wxyz_to_xyzw(motion.root_quat), motion.joint_pos], axis=1)
        np.savetxt(path, rows, delimiter=",", fmt="%.8f")
