"""experiments/cpu_long/getup_states.py: states along a policy's get-ups, written as a GRSI state file
that a recovery row trains on with ``recovery.fallen.path`` (the released policy in ../shared; the
get-up test skips without it); and rise_from.py, which runs policies from those states."""
import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO, SHARED, compose
from kfa.evaluation.recovery import heldout_states
from kfa.files import file_sha256
from kfa.grsi.poses import inspect_poses
from kfa.grsi.store import load_states, states_sha256
from kfa.launch.schema import validate_config
from kfa.motion.default_motion import SHIPPED

SCRIPT = REPO / "experiments" / "cpu_long" / "getup_states.py"
POLICY = SHARED / "policies" / "kfa969_single_leg_stance.onnx"
CLIP = SHARED / "motions" / "kfa969_single_leg_stance_qpos.npz"


def _script(args: list[str], cwd) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPT), *args], cwd=cwd, capture_output=True, text=True, timeout=900)


@pytest.mark.parametrize("case", ["no_policy", "not_onnx", "trials"])
def test_bad_input_ends_in_one_line_and_writes_nothing(case, tmp_path):
    out = tmp_path / "g.npz"
    args, expect = {"no_policy": (["--policy", str(tmp_path / "none.onnx")], "--policy: "),
                    "not_onnx": (["--policy", str(REPO / "README.md")], "not a loadable ONNX model"),
                    "trials": (["--policy", str(REPO / "README.md"), "--trials", "0"], "--trials and --every")}[case]
    res = _script([*args, "--motion", str(SHIPPED), "--out", str(out)], tmp_path)
    last = res.stderr.strip().splitlines()[-1]
    assert res.returncode != 0 and expect in last and "Traceback" not in res.stderr
    assert not list(tmp_path.glob("g*"))


@pytest.mark.slow
def test_states_along_the_released_get_ups_train_a_recovery_row(robot, tmp_path):
    if not POLICY.is_file() or not CLIP.is_file():
        pytest.skip(f"needs the released policy and the 969 clip in {SHARED}")
    out = tmp_path / "getups.npz"
    res = _script(["--trials", "3", "--every", "10", "--time", "4", "--override", "recovery.fallen.num_states=8",
                   "--out", str(out)], tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    states = load_states(out, robot)  # validated as recovery.fallen.path loads it
    with np.load(out) as z:
        trial, progress, gap = z["trial"], z["progress"], z["shoulder_gap"]
    prov = states.provenance
    assert prov["trials"] == 3 and prov["policy"]["sha256"] == file_sha256(POLICY)
    assert len(trial) == len(progress) == len(gap) == states.num_states == prov["states"]
    assert prov["stood"] == len(np.unique(trial)) >= 1 and (progress == 0).sum() == prov["stood"]
    for t in np.unique(trial):
        p, g = progress[trial == t], gap[trial == t]
        assert p[0] == 0 and np.all(np.diff(p) > 0) and p[-1] == 1
        assert g[0] > 0.5 > g[-1]  # a fallen start (beyond tau_h) to a risen state
    assert np.all(states.source == 0) and np.all(states.qpos[:, :2] == 0)
    assert np.abs(inspect_poses(robot, states.qpos).lowest).max() < 1e-6  # grounded, as GRSI stores states
    assert out.name in out.with_suffix(".md").read_text()

    row = ["+experiment=recover_tracking_first", "recovery.fallen.num_states=8"]
    plain = validate_config(compose(row))
    spec = validate_config(compose([*row, f"recovery.fallen.path={out}"]))
    plugin, params = spec.recovery.fallen
    fallen = plugin.obj(params, robot, _Reference(), np.random.default_rng(0), key="recovery.fallen")
    qpos, qvel = fallen.sample(np.zeros(5, dtype=int))
    assert np.all(qvel == 0) and all(any(np.allclose(q[2:], s[2:]) for s in states.qpos) for q in qpos)
    held = heldout_states(robot, plain.eval, plain.recovery, progress=False)
    held_too = heldout_states(robot, spec.eval, spec.recovery, progress=False)
    assert states_sha256(held[2]) == states_sha256(held_too[2])  # evaluation's held-out states are unchanged


class _Reference:
    root_pos = np.zeros((1, 3))


RISE = REPO / "experiments" / "cpu_long" / "rise_from.py"
GETUPS = REPO / "experiments" / "cpu_long" / "getup_states" / "kfa969_single_leg_stance_getups.npz"


def _rise(args: list[str], cwd) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(RISE), *args], cwd=cwd, capture_output=True, text=True, timeout=900)


@pytest.mark.parametrize("case", ["no_target", "no_states", "no_progress", "per_share"])
def test_rise_from_refuses_bad_input_in_one_line_and_writes_nothing(case, smoke_run, tmp_path):
    plain = tmp_path / "plain.npz"
    np.savez(plain, qpos=np.zeros((2, 36)))
    ckpt = str(sorted((smoke_run / "train").glob("model_*.pt"))[-1])
    args, expect = {"no_target": ([str(tmp_path / "none.pt")], "no such checkpoint"),
                    "no_states": ([ckpt, "--states", str(tmp_path / "none.npz")], "--states: "),
                    "no_progress": ([ckpt, "--states", str(plain)], "no 'progress' array"),
                    "per_share": ([ckpt, "--per-share", "0"], "--per-share must be")}[case]
    res = _rise([*args, "--out", str(tmp_path / "r.md")], tmp_path)
    last = res.stderr.strip().splitlines()[-1]
    assert res.returncode != 0 and expect in last and "Traceback" not in res.stderr
    assert not list(tmp_path.glob("r.*"))


def test_rise_from_counts_trials_per_share_of_the_get_up(smoke_run, tmp_path):
    ckpt = sorted((smoke_run / "train").glob("model_*.pt"))[-1]
    out = tmp_path / "rise.md"
    res = _rise([str(ckpt), f"zero:{smoke_run}", "--per-share", "2", "--time", "0.3", "--out", str(out)], tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    record = json.loads(out.with_suffix(".json").read_text())
    names = [f"{smoke_run.name}/{ckpt.name}", f"zero action ({smoke_run.name}'s environments)"]
    assert list(record["results"]) == names and all(n in out.read_text() for n in names)
    with np.load(GETUPS) as z:
        progress = z["progress"]
    rows = record["rows"]
    assert [len(r) for r in rows] == [2] * 5 and len({i for r in rows for i in r}) == 10
    assert progress[rows[0]].max() == 0 and progress[rows[-1]].min() >= 0.75  # lying, then the last quarter
    for per in record["results"].values():
        assert [p["num_trials"] for p in per] == [2] * 5
        # 0.3 s is too short to rise or fall far: the last quarter's states stay higher than the lying ones
        assert per[-1]["median_min_shoulder_gap_m"] < per[0]["median_min_shoulder_gap_m"]
