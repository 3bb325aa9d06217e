"""End-to-end runs of ``python -m kfa.run`` in subprocesses (compute=smoke: seconds each)."""

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import REPO, run_kfa, shared_motion
from kfa.grsi.store import states_sha256

pytestmark = pytest.mark.slow
SMOKE = ["+experiment=ablation_beyondmimic", "compute=smoke"]


def _metrics(run_dir: Path) -> dict:
    return json.loads((run_dir / "metrics.json").read_text())


@pytest.fixture(scope="module")
def trained(smoke_run):
    return smoke_run


def test_main_job_leaves_a_complete_run_folder(trained):
    m = _metrics(trained)
    for key in ("success", "e_mpboe", "smoothness"):
        assert math.isfinite(m[key])
    assert m["num_trials"] == 2 and m["algorithm"] == "rsl_ppo" and len(m["trials"]) == 2
    assert (trained / "train" / "model_1.pt").is_file()
    assert (trained / "resolved_config.yaml").is_file() and (trained / ".hydra" / "overrides.yaml").is_file()
    prov = json.loads((trained / "provenance.json").read_text())
    assert prov["packages"]["rsl-rl-lib"].startswith("6.") and "commit" in prov["kfa_git"]
    assert (trained / "eval_table.md").read_text().count("|") > 10
    assert (trained / "eval_tracking.png").stat().st_size > 1000
    from PIL import Image

    with Image.open(trained / "eval_trial0.gif") as gif:  # trial 0 beside its reference, up to its failure
        assert gif.n_frames >= 2 and gif.size == (640, 240)
    assert "train: iteration 2/2, mean reward" in (trained / "run.log").read_text()  # no terminal: progress records
    assert (trained / "train_curves.png").stat().st_size > 1000
    lines = (trained / "train" / "metrics.jsonl").read_text().splitlines()
    assert [json.loads(x)["iteration"] for x in lines] == [0, 1]
    assert any("Episode_Reward/motion_relative_body_position" in json.loads(x) for x in lines)


def test_resume_continues_from_the_checkpoint(trained, tmp_path):
    out = tmp_path / "resumed"
    res = run_kfa([*SMOKE, f"resume={trained}", "algo.max_iterations=3", f"hydra.run.dir={out}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    its = [json.loads(x)["iteration"] for x in (out / "train" / "metrics.jsonl").read_text().splitlines()]
    assert its == [2] and (out / "train" / "model_2.pt").is_file()


def test_resume_with_nothing_left_to_train_says_so_and_keeps_the_checkpoint(trained, tmp_path):
    out = tmp_path / "nothing"
    res = run_kfa([*SMOKE, f"resume={trained}", "algo.max_iterations=2", "eval.video=false", f"hydra.run.dir={out}"],
                  cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "already at algo.max_iterations=2; nothing to train" in res.stdout + res.stderr
    assert (out / "train" / "model_1.pt").is_file() and (out / "metrics.json").is_file()


def test_resume_with_other_networks_is_refused_before_anything_is_written(trained, tmp_path):
    out = tmp_path / "mismatch"
    res = run_kfa([*SMOKE, f"resume={trained}", "compute.actor_hidden_dims=[16,16]", f"hydra.run.dir={out}"], cwd=REPO)
    err = [line for line in res.stderr.splitlines() if line.strip()]
    assert res.returncode == 2 and len(err) == 1 and "does not match this config's networks" in err[0], res.stderr
    assert not out.exists()


def test_same_seed_same_evaluation_numbers(trained, tmp_path):
    out = tmp_path / "again"
    res = run_kfa([*SMOKE, f"hydra.run.dir={out}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    assert _metrics(out)["trials"] == _metrics(trained)["trials"]


@pytest.mark.parametrize("motion", [None, "kfa969_single_leg_stance_qpos.npz", "holosoma_crawl_slope.npz"])
def test_reference_replay_evaluates_without_training(tmp_path, motion):
    extra = [] if motion is None else [f"motion.path={shared_motion(motion)}"]
    res = run_kfa(["+experiment=ablation_beyondmimic", "algo=reference_replay", "eval.num_trials=2", *extra,
                   "eval.recovery_trials=0", "eval.video=false", f"hydra.run.dir={tmp_path / 'rr'}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    m = _metrics(tmp_path / "rr")
    assert m["algorithm"] == "reference_replay" and m["successes"] == 0  # the bare robot falls
    assert all(t["tracked_s"] < 3.0 for t in m["trials"]) and not (tmp_path / "rr" / "train").exists()


@pytest.mark.parametrize("override,expected", [
    ("+reward.terms.action_rate.wieght=1", "unknown parameter 'wieght' (did you mean 'weight'?)"),
    ("reward.terms.action_rate.weight=abc", "reward.terms.action_rate.weight: expected a number"),
    ("sampler.name=adaptive", "unknown sampler 'adaptive'"),
    ("motion.path=/nonexistent/clip.npz", "/nonexistent/clip.npz: no such motion file"),
    ("+reward.terms.motion_relative_body_position.bodies=[foo_link]",
     "reward.terms.motion_relative_body_position: bodies ['foo_link'] are not tracked"),
    ("+reward.terms.action_rate.joints=[foo]", "reward.terms.action_rate: joints: pattern 'foo' matches no joint"),
    ("eval.start_frame=1000", "eval.start_frame: must be in [0, 574]"),
    ("env.end_of_motion=loop", "env.end_of_motion: expected one of ['timeout', 'restart', 'terminate']"),
])
def test_bad_input_is_one_line_nonzero_and_leaves_nothing(tmp_path, override, expected):
    out = tmp_path / "bad"
    res = run_kfa([*SMOKE, override, f"hydra.run.dir={out}"], cwd=REPO)
    assert res.returncode != 0
    err = [line for line in res.stderr.splitlines() if line.strip()]
    assert len(err) == 1 and expected in err[0] and err[0].startswith("kfa: error:"), res.stderr
    assert "Traceback" not in res.stderr and not out.exists()


def test_bad_motion_content_is_reported(tmp_path):
    bad = tmp_path / "short.npz"
    import numpy as np

    np.savez(bad, fps=50, qpos=np.zeros((10, 30)))
    res = run_kfa([*SMOKE, f"motion.path={bad}", f"hydra.run.dir={tmp_path / 'o'}"], cwd=REPO)
    assert res.returncode == 2 and "expected 7 + 29" in res.stderr and str(bad) in res.stderr


@pytest.mark.parametrize("override,expected", [("+experiment=nope", "experiment/nope"), ("seed=1.5", "seed")])
def test_composition_errors_name_the_key(tmp_path, override, expected):
    res = run_kfa([override, f"hydra.run.dir={tmp_path / 'o'}"], cwd=REPO)
    assert res.returncode != 0 and expected in res.stderr and "Traceback" not in res.stderr
    assert not (tmp_path / "o").exists()


def test_wandb_offline_run_lands_in_the_run_folder(tmp_path):
    out = tmp_path / "wb"
    res = run_kfa([*SMOKE, "logger=wandb", f"hydra.run.dir={out}"], cwd=REPO,
                  env={"WANDB_MODE": "offline", "WANDB_DIR": str(tmp_path / "elsewhere")})
    assert res.returncode == 0, res.stderr[-3000:]
    assert list((out / "wandb").glob("offline-run-*")) and (out / "wandb_id.txt").is_file()
    # the evaluation reaches the same wandb run: its plots are in that run's media
    assert list((out / "wandb").glob("offline-run-*/files/media/images/eval/tracking_*.png"))
    again = tmp_path / "wb_resumed"
    res = run_kfa([*SMOKE, "logger=wandb", f"resume={out}", "algo.max_iterations=3", f"hydra.run.dir={again}"],
                  cwd=REPO, env={"WANDB_MODE": "offline", "WANDB_DIR": str(tmp_path / "elsewhere")})
    assert res.returncode == 0, res.stderr[-3000:]
    assert (again / "wandb_id.txt").read_text() == (out / "wandb_id.txt").read_text()  # the same wandb run


def test_installed_wheel_carries_configs_and_assets(tmp_path):
    res = subprocess.run([sys.executable, "-m", "pip", "wheel", "-v", "--no-deps", "--no-build-isolation",
                          "-w", str(tmp_path), str(REPO)], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    import zipfile

    # every folder that ships is declared in pyproject's packages: setuptools warns once per one that is not
    absent = [line.strip() for line in (res.stdout + res.stderr).splitlines() if "is absent from the `packages`" in line]
    assert not absent, absent
    names = set(zipfile.ZipFile(next(tmp_path.glob("kfa_humanoid-*.whl"))).namelist())
    assert {f"kfa/conf/{p.relative_to(REPO / 'conf').as_posix()}" for p in (REPO / "conf").rglob("*.yaml")} <= names
    assert {"kfa/conf/config.yaml", "kfa/conf/experiment/ablation_beyondmimic.yaml", "kfa/conf/robot/g1_29dof.yaml",
            "kfa/assets/robots/g1/g1_29dof.xml", "kfa/assets/robots/g1/NOTICE",
            "kfa/assets/motions/default_horse_punch_single_leg.npz"} <= names
    assert any(n.startswith("kfa/plugins/reward/") for n in names)


def test_unknown_experiment_is_one_line_with_a_hint(tmp_path):
    res = run_kfa(["+experiment=ablation_feet_slip_w4", f"hydra.run.dir={tmp_path / 'o'}"], cwd=tmp_path)
    err = [line for line in res.stderr.splitlines() if line.strip()]
    assert res.returncode == 2 and len(err) == 1, res.stderr
    assert "experiment/ablation_feet_slip_w4.yaml" in err[0] and "did you mean 'ablation_feet_slip_w5'?" in err[0]
    assert not (tmp_path / "o").exists()


def test_run_record_holds_the_values_that_ran_and_absolute_input_paths(tmp_path):
    import hashlib
    import shutil

    from kfa.motion.default_motion import SHIPPED

    shutil.copy(SHIPPED, tmp_path / "clip.npz")
    out = tmp_path / "rec"
    res = run_kfa(["+experiment=ablation_beyondmimic", "compute=smoke", "algo=reference_replay", "env.num_envs=4",
                   "motion.path=clip.npz", "eval.num_trials=1", "eval.recovery_trials=1", "eval.video=false",
                   f"hydra.run.dir={out}"], cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    m = _metrics(out)
    assert m["budget"]["ran"]["num_envs"] == 4 and m["budget"]["label"] == "compute=smoke"
    motion = m["inputs"]["motion"]
    assert motion["path"] == str((tmp_path / "clip.npz").resolve())
    assert motion["sha256"] == hashlib.sha256(SHIPPED.read_bytes()).hexdigest()
    held = m["inputs"]["heldout_states"]
    assert Path(held["path"]).is_absolute() and held["arrays_sha256"] == states_sha256(held["path"])


def test_variants_get_their_own_clean_folder_names(tmp_path):
    args = ["+experiment=ablation_beyondmimic", "compute=smoke", "algo=reference_replay", "eval.num_trials=1",
            "eval.recovery_trials=0", "eval.video=false", "eval.plot=false"]
    res = run_kfa(["-m", *args, '+reward.terms.kr={type:action_rate,weight:-0.2}', "seed=0,1"], cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    roots = list((tmp_path / "multirun").iterdir())
    assert len(roots) == 1  # one sweep root holds every job
    jobs = sorted(p.name for p in roots[0].iterdir() if p.is_dir())
    assert len(jobs) == 2 and all("algo=reference_replay" in j and "reward.terms.kr=" in j for j in jobs)
    assert jobs[0].startswith("0_ablation_beyondmimic_") and "seed=0" in jobs[0] and "seed=1" in jobs[1]
    assert not any(c in j for j in jobs for c in "{}[],'\"")


def test_folder_suffix_is_clean_and_bounded():
    from kfa.launch.resolvers import MAX_SUFFIX, folder_suffix

    assert folder_suffix("") == ""
    assert folder_suffix("algo=reference_replay__seed=1") == "_algo=reference_replay__seed=1"
    long_a, long_b = "x=" + "a" * 300, "x=" + "a" * 299 + "b"
    assert len(folder_suffix(long_a)) == MAX_SUFFIX + 1 and folder_suffix(long_a) != folder_suffix(long_b)
    assert folder_suffix("+r={type:a,w:[1,2]}__p='q'") == "_+r=-type-a-w-1-2-__p=-q"


def test_tensorboard_logger_writes_event_files_beside_the_jsonl(tmp_path):
    out = tmp_path / "tb"
    res = run_kfa([*SMOKE, "logger=tensorboard", "eval.num_trials=1", "eval.recovery_trials=0", "eval.video=false",
                   f"hydra.run.dir={out}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    events = list((out / "train").glob("events.out.tfevents.*"))
    assert events and events[0].stat().st_size > 100 and (out / "train" / "metrics.jsonl").is_file()


def test_wall_clock_budget_stops_ppo_after_a_logged_and_saved_iteration(tmp_path):
    out = tmp_path / "budget"
    res = run_kfa([*SMOKE, "algo.max_iterations=50", "algo.max_time_s=0.001", "eval.video=false",
                   "eval.recovery_trials=0", f"hydra.run.dir={out}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    its = [json.loads(x)["iteration"] for x in (out / "train" / "metrics.jsonl").read_text().splitlines()]
    assert its == [0] and (out / "train" / "model_0.pt").is_file()
    budget = json.loads((out / "metrics.json").read_text())["budget"]
    assert budget["iterations"] == 1 and budget["ran"]["max_iterations"] == 50
    assert "algo.max_time_s=0.001 s spent after iteration 1 of 50" in (out / "run.log").read_text()
