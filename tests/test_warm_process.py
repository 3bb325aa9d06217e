"""The warm runner (tests/warm_process.py) must give what a fresh ``python -m`` process gives: the
same exit status and output for the same command, in the same directory and environment."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest
import warm_process
from warm_process import run_module


def fresh(module: str, args: list[str], cwd, env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", module, *args], cwd=cwd, capture_output=True, text=True, timeout=300,
                          env={**os.environ, **(env or {})}, check=False)


@pytest.mark.parametrize("module, args", [
    ("kfa.run", ["+experiment=ablation_beyondmimic", "compute=smoke", "env.num_envs=0"]),  # bad input: exit 2
    ("kfa.run", ["+experiment=no_such_row"]),
    ("kfa.data", ["info", "default", "--json"]),  # stdout, run from a directory outside the repository
    ("kfa.plugins", ["show", "reward", "feet_slipp"]),
])
def test_a_warm_run_exits_and_prints_as_a_fresh_process(module, args, tmp_path):
    if os.environ.get("KFA_TEST_FRESH_PROCESS") == "1":
        pytest.skip("KFA_TEST_FRESH_PROCESS=1: every command runs fresh")
    warm = run_module(module, args, cwd=tmp_path)
    plain = fresh(module, args, cwd=tmp_path)
    assert warm_process._zygote is not None and warm_process._zygote.alive()  # it did run warm
    assert (warm.returncode, warm.stdout, warm.stderr) == (plain.returncode, plain.stdout, plain.stderr)
    assert not any(tmp_path.iterdir())  # nothing written where the command ran, by either


def test_the_child_sees_the_working_directory_environment_and_module_path_it_was_given(tmp_path):
    """A module in the working directory is importable (``python -m`` puts it first on sys.path), and
    variables set for this run reach it; neither leaks into the next run."""
    (tmp_path / "probe_mod.py").write_text(
        "import os, sys\nprint(os.getcwd(), os.environ.get('KFA_PROBE'), sys.argv[1:])\nsys.exit(3)\n")
    res = run_module("probe_mod", ["a", "b=1"], cwd=tmp_path, env={"KFA_PROBE": "x"})
    assert (res.returncode, res.stdout.split()) == (3, [str(tmp_path), "x", "['a',", "'b=1']"])
    other = tmp_path / "other"
    other.mkdir()
    res = run_module("probe_mod", [], cwd=other)
    assert res.returncode == 1 and "No module named probe_mod" in res.stderr


def test_pythonpath_entries_come_after_the_working_directory_as_in_a_fresh_interpreter(tmp_path):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "probe_path_mod.py").write_text("import sys\nprint(sys.path[:2])\n")
    env = {"PYTHONPATH": str(tmp_path / "lib")}
    warm, plain = run_module("probe_path_mod", [], cwd=tmp_path, env=env), fresh("probe_path_mod", [], tmp_path, env)
    assert warm.returncode == plain.returncode == 0
    assert warm.stdout == plain.stdout == f"{[str(tmp_path), str(tmp_path / 'lib')]}\n"


def test_an_environment_that_changes_imports_runs_fresh(tmp_path):
    """Hydra scanned its plugins when the zygote imported it, and thread variables are read at
    import: runs that change them are started fresh by this process, the others by the zygote."""
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "probe_pid_mod.py").write_text("import os\nprint(os.getppid())\n")
    lib = {"PYTHONPATH": str(tmp_path / "lib")}
    res = run_module("probe_pid_mod", [], cwd=tmp_path, env=lib)
    assert res.returncode == 0 and int(res.stdout) == warm_process._zygote.proc.pid
    res = run_module("probe_pid_mod", [], cwd=tmp_path, env={**lib, "OMP_NUM_THREADS": "7"})
    assert res.returncode == 0 and int(res.stdout) == os.getpid()
    (tmp_path / "lib" / "hydra_plugins").mkdir()
    res = run_module("probe_pid_mod", [], cwd=tmp_path, env=lib)
    assert res.returncode == 0 and int(res.stdout) == os.getpid()


def test_a_run_past_its_timeout_is_killed_and_raises(tmp_path):
    (tmp_path / "sleepy.py").write_text("import time\ntime.sleep(60)\n")
    with pytest.raises(subprocess.TimeoutExpired):
        run_module("sleepy", [], cwd=tmp_path, timeout=2)
    assert run_module("kfa.data", ["info", "default", "--json"], cwd=tmp_path).returncode == 0  # still serves


def test_a_burst_of_quick_commands_each_returns_its_own_status(tmp_path):
    """A child that exits at once sends its two reply lines together; each run must still return
    at once with its own exit status and output."""
    (tmp_path / "quick.py").write_text("import sys\nprint(sys.argv[1])\nsys.exit(int(sys.argv[1]) % 3)\n")
    for k in range(20):
        res = run_module("quick", [str(k)], cwd=tmp_path, timeout=10)
        assert (res.returncode, res.stdout) == (k % 3, f"{k}\n")
