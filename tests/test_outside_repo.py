"""Commands run from a directory other than the repository: the shipped default motion has a
name (``default``) that every command accepts, wherever kfa is installed."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from conftest import run_kfa
from kfa.errors import MotionFileError
from kfa.motion.default_motion import SHIPPED
from kfa.motion.io import detect_format, load_motion, resolve_motion_path


def test_default_names_the_shipped_motion(robot, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # no file called "default" here, and not the repository
    assert resolve_motion_path("default") == SHIPPED and SHIPPED.is_file()
    assert detect_format("default") == "gmr_qpos"
    assert load_motion("default", robot).num_frames == load_motion(SHIPPED, robot).num_frames


def test_a_missing_motion_names_the_working_directory_and_the_shipped_names(robot, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(MotionFileError) as err:
        load_motion("kfa/assets/motions/default_horse_punch_single_leg.npz", robot)
    msg = str(err.value)
    assert f"relative to the working directory {tmp_path}" in msg and "motion.path=default" in msg
    with pytest.raises(MotionFileError, match="no such motion file"):
        load_motion("defualt", robot)  # a name without a suffix is a missing file, not an unknown type


@pytest.mark.slow
def test_data_info_and_a_run_accept_default_outside_the_repository(tmp_path):
    info = subprocess.run([sys.executable, "-m", "kfa.data", "info", "default", "--json"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert info.returncode == 0, info.stderr
    assert json.loads(info.stdout)["file"] == str(SHIPPED)
    out = tmp_path / "run"
    res = run_kfa(["+experiment=ablation_beyondmimic", "compute=smoke", "algo=reference_replay", "motion.path=default",
                   "eval.num_trials=1", "eval.recovery_trials=0", "eval.video=false", f"hydra.run.dir={out}"],
                  cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["inputs"]["motion"]["path"] == str(SHIPPED) and metrics["inputs"]["motion"]["sha256"]
