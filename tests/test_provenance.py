"""Provenance of a run: the git commit and whether tracked files were changed."""

import shutil
import subprocess

import pytest

from kfa.provenance import git_commit

pytestmark = pytest.mark.skipif(shutil.which("git") is None, reason="git is not installed")


def _git(repo, *args):
    subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", *args], cwd=repo, check=True,
                   capture_output=True)


def test_dirty_means_changed_tracked_files_not_untracked_ones(tmp_path):
    _git(tmp_path, "init", "-q")
    (tmp_path / "a.py").write_text("x = 1\n")
    _git(tmp_path, "add", "a.py")
    _git(tmp_path, "commit", "-q", "-m", "one")
    clean = git_commit(tmp_path)
    assert len(clean["commit"]) == 40 and clean["dirty"] is False
    (tmp_path / "conf").symlink_to(tmp_path)  # e.g. a kfa/conf link in a PYTHONPATH checkout
    (tmp_path / "notes.txt").write_text("untracked")
    assert git_commit(tmp_path)["dirty"] is False
    (tmp_path / "a.py").write_text("x = 2\n")
    assert git_commit(tmp_path)["dirty"] is True


def test_outside_a_checkout_nothing_is_claimed(tmp_path):
    assert git_commit(tmp_path / "missing") == {"commit": None, "dirty": None}
