"""kfa's default reference motion, generated deterministically from joint-space keyframes:
default pose → horse stance with four punches → single-leg balance on the left leg → default.

The left foot is planted: for every frame the root pose is solved so that the left foot keeps
its initial world pose (flat on the floor), so the clip has no foot sliding by construction.

Regenerate the shipped file with ``python -m kfa.motion.default_motion``.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from kfa.geometry import quat_apply, quat_conj, quat_mul
from kfa.motion.io import save_motion
from kfa.motion.kinematics import lowest_point
from kfa.motion.motion import Motion
from kfa.robot import default_robot

FPS = 50.0
SHIPPED = Path(__file__).resolve().parent.parent / "assets" / "motions" / "default_horse_punch_single_leg.npz"

# (time s, {joint regex-free name: angle}) keyframes on top of the default pose; held between
# keyframes with cosine easing.
_LEG = {"hip_pitch": -0.312, "knee": 0.669, "ankle_pitch": -0.363}
_HORSE = {"hip_pitch": -0.75, "knee": 1.45, "ankle_pitch": -0.72}
_GUARD = {"shoulder_pitch": -0.3, "elbow": 1.5}
_PUNCH = {"shoulder_pitch": -1.45, "elbow": 0.05}


def _pose(legs=_LEG, left_arm=None, right_arm=None, roll=0.0, lift=0.0) -> dict[str, float]:
    p = {}
    for side in ("left", "right"):
        for j, v in legs.items():
            p[f"{side}_{j}_joint"] = v
        arm = (left_arm if side == "left" else right_arm) or {"shoulder_pitch": 0.2, "elbow": 0.6}
        for j, v in arm.items():
            p[f"{side}_{j}_joint"] = v
    p["left_shoulder_roll_joint"] = 0.2
    p["right_shoulder_roll_joint"] = -0.2
    # weight shift over the left foot: tilt both legs with hip roll / ankle roll
    p["left_hip_roll_joint"] = roll
    p["left_ankle_roll_joint"] = -roll
    p["right_hip_roll_joint"] = roll
    p["right_ankle_roll_joint"] = -roll
    if lift:
        p["right_hip_pitch_joint"] = -0.312 - 0.9 * lift
        p["right_knee_joint"] = 0.669 + 1.1 * lift
        p["right_ankle_pitch_joint"] = -0.363 - 0.2 * lift
        p["right_hip_roll_joint"] = roll - 0.05 * lift
    return p


KEYFRAMES: list[tuple[float, dict[str, float]]] = [
    (0.0, _pose()),
    (1.0, _pose()),
    (2.0, _pose(_HORSE, _GUARD, _GUARD)),
    (2.5, _pose(_HORSE, _GUARD, _GUARD)),
    (2.9, _pose(_HORSE, _PUNCH, _GUARD)),
    (3.3, _pose(_HORSE, _GUARD, _GUARD)),
    (3.7, _pose(_HORSE, _GUARD, _PUNCH)),
    (4.1, _pose(_HORSE, _GUARD, _GUARD)),
    (4.5, _pose(_HORSE, _PUNCH, _GUARD)),
    (4.9, _pose(_HORSE, _GUARD, _GUARD)),
    (5.3, _pose(_HORSE, _GUARD, _PUNCH)),
    (5.7, _pose(_HORSE, _GUARD, _GUARD)),
    (6.7, _pose()),
    (7.5, _pose(roll=-0.22)),
    (8.3, _pose(roll=-0.22, lift=1.0)),
    (9.3, _pose(roll=-0.22, lift=1.0)),
    (10.1, _pose(roll=-0.22)),
    (10.9, _pose()),
    (11.5, _pose()),
]


def _joint_trajectory(joint_names: list[str], fps: float) -> np.ndarray:
    times = np.array([k[0] for k in KEYFRAMES])
    values = np.array([[k[1].get(j, 0.0) for j in joint_names] for k in KEYFRAMES])
    t = np.arange(int(round(times[-1] * fps)) + 1) / fps
    seg = np.clip(np.searchsorted(times, t, side="right") - 1, 0, len(times) - 2)
    a = (t - times[seg]) / (times[seg + 1] - times[seg])
    a = 0.5 - 0.5 * np.cos(np.pi * np.clip(a, 0.0, 1.0))  # cosine easing: zero velocity at keys
    return values[seg] + (values[seg + 1] - values[seg]) * a[:, None]


def generate(robot) -> Motion:
    """Build the default motion on ``robot`` (joints in the robot's order)."""
    m = robot.model
    d = mujoco.MjData(m)
    joints = _joint_trajectory(robot.joint_names, FPS)
    foot = robot.body_id("left_ankle_roll_link")
    T = joints.shape[0]
    root_pos = np.zeros((T, 3))
    root_quat = np.zeros((T, 4))
    planted_pos = planted_quat = None
    for t in range(T):
        d.qpos[:] = 0.0
        d.qpos[3] = 1.0
        d.qpos[robot.qpos_adr] = joints[t]
        mujoco.mj_kinematics(m, d)
        rel_pos, rel_quat = d.xpos[foot].copy(), d.xquat[foot].copy()  # foot pose in the root frame
        if planted_pos is None:  # the root starts upright at the origin: plant the foot there
            planted_pos, planted_quat = rel_pos, rel_quat
        # root pose R such that R ⊗ rel = planted
        q_root = quat_mul(planted_quat, quat_conj(rel_quat))
        root_quat[t] = q_root
        root_pos[t] = planted_pos - quat_apply(q_root, rel_pos)
    motion = Motion(FPS, root_pos, root_quat, joints, list(robot.joint_names), source="kfa default motion")
    low = lowest_point(robot, motion)
    motion.root_pos[:, 2] += 0.0 - low[0]  # lowest point of the standing frame on the floor
    return motion


def main() -> None:
    robot = default_robot()
    motion = generate(robot)
    save_motion(motion, SHIPPED, "gmr_qpos")
    print(f"wrote {SHIPPED} ({motion.num_frames} frames at {motion.fps:g} fps)")


if __name__ == "__main__":
    main()
