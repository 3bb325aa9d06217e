"""The real clips in ../shared/motions (skipped when absent): info, classify, stats, process."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from kfa.data.__main__ import main
from kfa.data.info import clip_info
from kfa.data.pipeline import stats_clip
from kfa.motion.io import read_npz

SHARED = Path(__file__).resolve().parents[1].parent / "shared" / "motions"
SINGLE = SHARED / "kfa969_single_leg_stance_qpos.npz"
CRAWL = SHARED / "holosoma_crawl_slope.npz"
pytestmark = pytest.mark.skipif(not (SINGLE.is_file() and CRAWL.is_file()), reason="../shared/motions is absent")


def test_info(robot):
    single = clip_info(SINGLE, robot)
    assert single["format"] == "gmr_qpos" and single["frames"] == 784 and single["fps"] == 50.0
    assert single["class"] == "Ground" and single["joint_names"] is not None and len(single["joint_names"]) == 29
    assert single["duration"] == pytest.approx(783 / 50)
    crawl = clip_info(CRAWL, robot)
    assert crawl["format"] == "beyondmimic" and crawl["frames"] == 959 and len(crawl["body_names"]) == 51
    assert crawl["root_height"][0] == pytest.approx(0.38, abs=0.01)
    assert crawl["class"] == "Ground"  # crawling up a slope: never airborne
    assert crawl["lowest_point"][1] > 0.3  # the slope lifts the robot off z = 0


def test_stats_are_sensible(robot):
    s = stats_clip(SINGLE)
    c = stats_clip(CRAWL)
    assert (s.frames, c.frames) == (784, 959)
    assert s.label == c.label == "Ground"
    for x in (s, c):
        assert 0 < x.joint_vel_abs < 3 and 0 < x.body_lin_vel_abs < 3 and 0 < x.body_ang_vel_abs < 10
        assert abs(x.joint_vel) <= x.joint_vel_abs and abs(x.body_lin_vel) <= x.body_lin_vel_abs
    assert c.body_lin_vel_abs > s.body_lin_vel_abs  # crawling moves, single-leg stance mostly stands


def test_process_both(capsys, tmp_path, robot):
    raw = tmp_path / "raw"
    raw.mkdir()
    for f in (SINGLE, CRAWL):
        (raw / f.name).write_bytes(f.read_bytes())
    out = tmp_path / "out"
    assert main(["process", str(raw), str(out), "--quiet", "--jobs", "2"]) == 0
    text = capsys.readouterr().out
    assert "2 written" in text and "0 failed" in text
    for f, frames in ((SINGLE, 784), (CRAWL, 959)):
        a = read_npz(out / f.name)
        assert a["joint_pos"].shape == (frames, 36) and list(a["joint_names"]) == robot.joint_names
        low = a["body_pos_w"][:, :, 2].min()
        assert low > -0.1
    assert main(["classify", str(out), "--quiet"]) == 0
    assert "2 Ground, 0 Jump" in capsys.readouterr().out
    from kfa.motion.ground import ground_heights
    from kfa.motion.io import load_motion

    m = load_motion(out / SINGLE.name, robot)
    low = ground_heights(robot, m).lowest
    assert low.min() > -0.001 and np.median(np.abs(low)) < 0.005
