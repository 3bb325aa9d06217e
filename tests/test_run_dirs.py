"""A failed run removes only what it created (issue: a config error deleted the user's folders)."""

import pytest

from conftest import REPO, run_kfa

pytestmark = pytest.mark.slow
BAD = ["+experiment=ablation_beyondmimic", "compute=smoke", "sampler.name=adaptive"]  # fails at validation


def _fails_one_line(res) -> None:
    err = [line for line in res.stderr.splitlines() if line.strip()]
    assert res.returncode == 2 and len(err) == 1 and "unknown sampler 'adaptive'" in err[0], res.stderr


def test_existing_folder_with_user_logs_is_kept(tmp_path):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.log").write_text("my own log\n")
    (mine / "data.txt").write_text("keep\n")
    _fails_one_line(run_kfa([*BAD, f"hydra.run.dir={mine}"], cwd=REPO))
    assert sorted(p.name for p in mine.iterdir()) == ["data.txt", "notes.log"]
    assert (mine / "notes.log").read_text() == "my own log\n"


def test_run_dir_dot_from_an_empty_working_directory_keeps_it(tmp_path):
    cwd = tmp_path / "empty"
    cwd.mkdir()
    _fails_one_line(run_kfa([*BAD, "hydra.run.dir=."], cwd=cwd))
    assert cwd.is_dir() and list(cwd.iterdir()) == []  # .hydra and the job log are gone, the folder stays


def test_run_dir_dotdot_keeps_the_parent_and_its_files(tmp_path):
    parent = tmp_path / "parent"
    (parent / "child").mkdir(parents=True)
    (parent / "old.log").write_text("x")
    _fails_one_line(run_kfa([*BAD, "hydra.run.dir=.."], cwd=parent / "child"))
    assert sorted(p.name for p in parent.iterdir()) == ["child", "old.log"]


def test_new_nested_run_dir_is_removed_with_the_parents_it_created(tmp_path):
    out = tmp_path / "a" / "b" / "run"
    _fails_one_line(run_kfa([*BAD, f"hydra.run.dir={out}"], cwd=REPO))
    assert list(tmp_path.iterdir()) == []


def test_existing_dot_hydra_of_an_earlier_run_is_not_removed(tmp_path):
    """A reused run folder: Hydra rewrites .hydra, which existed before; kfa leaves it."""
    out = tmp_path / "reused"
    (out / ".hydra").mkdir(parents=True)
    _fails_one_line(run_kfa([*BAD, f"hydra.run.dir={out}"], cwd=REPO))
    assert (out / ".hydra").is_dir()


@pytest.mark.parametrize("launcher", [["hydra/launcher=joblib", "hydra.launcher.n_jobs=2"], []], ids=["joblib", "basic"])
def test_sweep_whose_jobs_fail_leaves_nothing(tmp_path, launcher):
    sweep = tmp_path / "multirun" / "sweep"
    res = run_kfa(["-m", *BAD, "seed=0,1", *launcher, f"hydra.sweep.dir={sweep}"], cwd=REPO, timeout=600)
    assert res.returncode != 0
    assert "unknown sampler 'adaptive'" in res.stderr
    assert list(tmp_path.iterdir()) == [], sorted(str(p) for p in tmp_path.rglob("*"))


def test_sweep_into_an_existing_folder_keeps_its_files(tmp_path):
    sweep = tmp_path / "sweep"
    sweep.mkdir()
    (sweep / "readme.txt").write_text("mine")
    res = run_kfa(["-m", *BAD, "seed=0,1", f"hydra.sweep.dir={sweep}"], cwd=REPO, timeout=600)
    assert res.returncode != 0
    assert sorted(p.name for p in sweep.iterdir()) == ["readme.txt"]
