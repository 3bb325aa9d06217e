"""Ground/Jump classification and Table-2 statistics against hand-computed values."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from kfa.data.classify import ContactParams, airborne_mask, classify_heights
from kfa.motion.ground import ground_heights
from kfa.data.stats import clip_stats, group_table, markdown, to_csv
from kfa.data.synthetic import corrupt, jump_clip, squat_clip
from kfa.geometry import axis_angle_to_quat
from kfa.motion.kinematics import forward_kinematics
from kfa.motion.motion import Motion


def standing(robot, T=50, fps=50.0):
    m = Motion(fps, np.tile(robot.default_qpos()[:3], (T, 1)), np.tile([1.0, 0, 0, 0], (T, 1)),
               np.tile(robot.default_joint_pos, (T, 1)), list(robot.joint_names), source="stand")
    m.root_pos[:, 2] -= ground_heights(robot, m).lowest
    return m


def stats_of(robot, m, label="Ground"):
    return clip_stats(m, forward_kinematics(robot, m), label)


def test_translation_at_constant_velocity(robot):
    m = standing(robot)
    v = 0.5
    m.root_pos[:, 0] = v * np.arange(m.num_frames) / m.fps
    s = stats_of(robot, m)
    assert s.body_lin_vel == pytest.approx(v / 3, abs=1e-9)  # signed mean over x, y, z of every body
    assert s.body_lin_vel_abs == pytest.approx(v, abs=1e-9)
    assert s.body_ang_vel == pytest.approx(0.0, abs=1e-9) and s.body_ang_vel_abs == pytest.approx(0.0, abs=1e-9)
    assert s.joint_vel == 0.0 and s.frames == 50 and s.fps == 50.0


def test_spin_and_joint_ramp(robot):
    m = standing(robot)
    w = 1.2
    t = np.arange(m.num_frames) / m.fps
    spin = replace(m, root_quat=axis_angle_to_quat(np.stack([0 * t, 0 * t, w * t], 1)))
    s = stats_of(robot, spin)
    assert s.body_ang_vel == pytest.approx(w / 3, abs=1e-9)  # (0, 0, w) for every body
    assert s.body_ang_vel_abs == pytest.approx(w, abs=1e-9)
    ramp = stats_of(robot, replace(m, joint_pos=m.joint_pos - 0.3 * t[:, None]))
    assert ramp.joint_vel == pytest.approx(-0.3, abs=1e-9)
    assert ramp.joint_vel_abs == pytest.approx(0.3, abs=1e-9)


def test_group_table_means(robot):
    a = stats_of(robot, standing(robot, T=40))
    m = standing(robot, T=60)
    m.root_pos[:, 1] = -0.2 * np.arange(60) / 50.0
    b = stats_of(robot, m)
    j = stats_of(robot, jump_clip(robot).motion, "Jump")
    rows = {r["group"]: r for r in group_table([a, b, j])}
    assert rows["Ground"]["clips"] == 2 and rows["Jump"]["clips"] == 1 and rows["All"]["clips"] == 3
    assert rows["Ground"]["frames"] == pytest.approx(50.0)
    assert rows["Ground"]["body_lin_vel"] == pytest.approx((0.0 + -0.2 / 3) / 2, abs=1e-9)
    assert rows["Ground"]["body_lin_vel_abs"] == pytest.approx(0.1, abs=1e-9)
    assert rows["All"]["frames"] == pytest.approx((40 + 60 + j.frames) / 3)
    assert rows["Jump"]["joint_vel"] == pytest.approx(j.joint_vel)
    md = markdown(list(rows.values()))
    assert md.count("\n") == 4 and md.splitlines()[2].startswith("| Ground | 2 | 50.0 |")
    csv = to_csv(list(rows.values())).splitlines()
    assert csv[0].startswith("group,clips,fps,joint_vel") and len(csv) == 4


def test_classification(robot):
    jump = jump_clip(robot, flight=0.3)
    assert classify_heights(ground_heights(robot, jump.motion), 50.0).label == "Jump"
    raw = corrupt(jump.motion, drift=0.10, jitter=0.004, seed=3)
    c = classify_heights(ground_heights(robot, raw), 50.0)
    assert c.label == "Jump" and 0.2 <= c.longest_flight <= 0.32
    squat = corrupt(squat_clip(robot).motion, drift=0.12, jitter=0.004, seed=1)
    assert classify_heights(ground_heights(robot, squat), 50.0).label == "Ground"
    # the floor reference matters on a drifting clip: z = 0 sees the drift as flight
    lifted = replace(squat, root_pos=squat.root_pos + [0, 0, 0.2])
    assert classify_heights(ground_heights(robot, lifted), 50.0, ContactParams(floor="flat")).label == "Jump"
    assert classify_heights(ground_heights(robot, lifted), 50.0).label == "Ground"


def test_airborne_mask_matches_truth(robot):
    jump = jump_clip(robot, flight=0.4)
    mask = airborne_mask(ground_heights(robot, jump.motion), 50.0)
    assert np.array_equal(mask, jump.airborne)
    feet = airborne_mask(ground_heights(robot, jump.motion), 50.0, ContactParams(support="feet"))
    assert np.array_equal(feet, jump.airborne)
    with pytest.raises(ValueError, match="support"):
        ContactParams(support="hands").check()
