"""Sweeps that survive their jobs (``python -m kfa.run -m``): pre-flight of every job, isolated
failures with ``error.txt`` and ``status.json``, a summary, and resume in the same sweep folder.
Real Hydra multiruns through the basic and joblib launchers, compute=smoke."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import run_kfa

pytestmark = pytest.mark.slow
FAST_EVAL = ["eval.num_trials=1", "eval.recovery_trials=0", "eval.video=false", "eval.plot=false"]
SMOKE = ["+experiment=ablation_beyondmimic", "compute=smoke", *FAST_EVAL]

PLUGIN = '''
"""Test-only reward: raises during training (more than one environment) after ``raise_after``
steps while the file ``armed`` exists; deletes ``delete`` first (an input removed mid-sweep)."""
import os
from dataclasses import dataclass

import numpy as np

from kfa.registry import register


@dataclass
class Params:
    raise_after: int = 0
    armed: str = ""
    delete: str = ""


_steps = {"n": 0}


@register("reward", "sweep_test_fault", params=Params)
def sweep_test_fault(state, p):
    n = len(state.body_pos_w)
    if p.raise_after > 0 and n > 1 and (not p.armed or os.path.exists(p.armed)):
        _steps["n"] += 1
        if _steps["n"] >= p.raise_after:
            if p.delete and os.path.exists(p.delete):
                os.remove(p.delete)
            raise RuntimeError(f"sweep test fault at training step {_steps['n']}")
    return np.zeros(n)
'''


@pytest.fixture(scope="module")
def plugin_path(tmp_path_factory):
    """A plugin package on PYTHONPATH, found through its ``kfa.plugins`` entry point."""
    site = tmp_path_factory.mktemp("plugin_site")
    (site / "kfa_sweep_testplugin").mkdir()
    (site / "kfa_sweep_testplugin" / "__init__.py").write_text(PLUGIN)
    info = site / "kfa_sweep_testplugin-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: kfa-sweep-testplugin\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[kfa.plugins]\nsweep_test = kfa_sweep_testplugin\n")
    (info / "top_level.txt").write_text("kfa_sweep_testplugin\n")
    return {"PYTHONPATH": os.pathsep.join([str(site), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)}


def _fault(**params) -> str:
    inner = ",".join(f"{k}:{v!r}" if isinstance(v, str) else f"{k}:{v}" for k, v in params.items())
    return "{type:sweep_test_fault,weight:0.0" + ("," + inner if inner else "") + "}"


def _jobs(sweep: Path) -> list[Path]:
    return sorted((p for p in sweep.iterdir() if p.is_dir() and p.name[0].isdigit()), key=lambda p: int(p.name.split("_")[0]))


def _status(job: Path) -> dict:
    return json.loads((job / "status.json").read_text())


def _lines(text: str) -> list[str]:
    return [line for line in text.splitlines() if line.strip()]


def _iterations(job: Path) -> list[int]:
    return [json.loads(x)["iteration"] for x in (job / "train" / "metrics.jsonl").read_text().splitlines()]


def test_preflight_reports_every_bad_job_and_runs_nothing(tmp_path):
    from kfa.motion.default_motion import SHIPPED

    sweep = tmp_path / "sweep"
    args = ["-m", *SMOKE, f"motion.path=/nonexistent.npz,{SHIPPED}", "seed=0,1", "hydra/launcher=joblib",
            f"hydra.sweep.dir={sweep}"]
    dry = run_kfa([*args, "+dry_run=true"], cwd=tmp_path)
    assert dry.returncode == 2, dry.stderr[-3000:]
    assert dry.stdout.count("BAD INPUT (motion.path=/nonexistent.npz)") == 2 and dry.stdout.count("ok, runs") == 2
    assert "kfa: 2 of 4 jobs have bad input" in dry.stdout and not sweep.exists()
    res = run_kfa(args, cwd=tmp_path)
    err = _lines(res.stderr)
    assert res.returncode == 2 and len(err) == 2, res.stderr[-3000:]
    for num, line in enumerate(err):  # one line per bad job: its number, the override, the error
        assert line.startswith(f"kfa: error: job {num} (motion.path=/nonexistent.npz): ")
        assert "/nonexistent.npz: no such motion file" in line
    assert not sweep.exists() and list(tmp_path.iterdir()) == []


def test_failures_are_isolated_recorded_and_run_again(tmp_path, plugin_path):
    """Basic launcher, three jobs: job 1 fails during training (and deletes the motion file),
    so job 2 meets bad input only when it starts; job 0 is done. The same command again skips
    job 0 and runs jobs 1 and 2 (job 1 from scratch)."""
    import shutil

    from kfa.motion.default_motion import SHIPPED

    clip, armed = tmp_path / "clip.npz", tmp_path / "armed"
    shutil.copy(SHIPPED, clip)
    armed.write_text("x")
    sweep = tmp_path / "sweep"
    faults = ",".join([_fault(), _fault(raise_after=30, armed=str(armed), delete=str(clip)), _fault()])
    args = ["-m", *SMOKE, f"motion.path={clip}", f"+reward.terms.fault={faults}", f"hydra.sweep.dir={sweep}"]
    res = run_kfa(args, cwd=tmp_path, env=plugin_path)
    assert res.returncode == 1, res.stderr[-3000:]
    jobs = _jobs(sweep)
    assert len(jobs) == 3 and [_status(j)["status"] for j in jobs] == ["done", "failed", "failed"]
    assert (jobs[0] / "metrics.json").is_file() and not (jobs[0] / "error.txt").exists()
    reason1 = (jobs[1] / "error.txt").read_text().splitlines()
    assert "sweep test fault at training step 30" in reason1[0] and "Traceback" in reason1[1]
    assert (jobs[1] / "train" / "model_0.pt").is_file() and not (jobs[1] / "metrics.json").exists()
    reason2 = (jobs[2] / "error.txt").read_text().splitlines()[0]
    assert f"{clip}: no such motion file" in reason2 and _status(jobs[2])["reason"] == reason2
    summary = [line for line in _lines(res.stderr) if line.startswith("kfa: ")]
    assert any("3 jobs: 1 done, 2 failed, 0 skipped" in line for line in summary), res.stderr[-3000:]
    assert any(line.startswith("kfa: failed: job 1 ") and str(jobs[1]) in line and "sweep test fault" in line
               for line in summary)
    assert any(line.startswith("kfa: failed: job 2 ") and "no such motion file" in line for line in summary)
    record = json.loads((sweep / "sweep.json").read_text())
    assert [j["folder"] for j in record["jobs"]] == [j.name for j in jobs]
    assert record["invocations"][0]["failed"] == 2

    shutil.copy(SHIPPED, clip)  # the input is back and the fault is disarmed: the same command again
    armed.unlink()
    done0 = (jobs[0] / "metrics.json").read_bytes()
    res = run_kfa(args, cwd=tmp_path, env=plugin_path)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "3 jobs: 2 done, 0 failed, 1 skipped" in res.stderr
    assert _jobs(sweep) == jobs and [_status(j)["status"] for j in jobs] == ["skipped", "done", "done"]
    assert (jobs[0] / "metrics.json").read_bytes() == done0  # not trained again
    assert _iterations(jobs[1]) == [0, 1] and not (jobs[1] / "error.txt").exists()  # from scratch
    st1 = _status(jobs[1])
    assert st1["attempt"] == 2 and st1["previous"][-1]["status"] == "failed" and st1["resumed_from"] is None
    assert all((j / "metrics.json").is_file() for j in jobs)
    assert len(json.loads((sweep / "sweep.json").read_text())["invocations"]) == 2


def test_joblib_failure_does_not_stop_the_sweep_and_another_sweep_is_refused(tmp_path, plugin_path):
    """Two jobs in parallel: each line a job prints (log records and their continuation lines,
    its failure) starts with its number; its run.log does not."""
    sweep = tmp_path / "sweep"
    args = ["-m", *SMOKE, f"+reward.terms.fault={_fault()},{_fault(raise_after=30)}", "hydra/launcher=joblib",
            "hydra.launcher.n_jobs=2", f"hydra.sweep.dir={sweep}"]
    res = run_kfa(args, cwd=tmp_path, env=plugin_path)
    assert res.returncode == 1, res.stderr[-3000:]
    jobs = _jobs(sweep)
    printed = [line for line in _lines(res.stdout) if "][HYDRA] " not in line]  # Hydra's own: the parent's
    assert printed and all(line.startswith(("[job 0] ", "[job 1] ")) for line in printed), res.stdout[-3000:]
    assert any(line.startswith("[job 0] [") and f"run folder: {jobs[0]}" in line for line in printed)
    assert any(line.startswith("[job 0] | rsl_ppo | ") for line in printed)  # inside the evaluation record
    assert any(line.startswith("[job 1] [") for line in printed)
    assert any(line.startswith("[job 1] kfa: job 1 failed: reward.terms.fault: ") for line in _lines(res.stderr))
    assert "[job " not in (jobs[0] / "run.log").read_text()
    assert [_status(j)["status"] for j in jobs] == ["done", "failed"]
    assert (jobs[0] / "metrics.json").is_file() and (jobs[0] / "train" / "model_1.pt").is_file()
    assert (jobs[1] / "error.txt").read_text().splitlines()[0].startswith("reward.terms.fault: reward plugin ")
    assert "2 jobs: 1 done, 1 failed, 0 skipped" in res.stderr
    before = (sweep / "sweep.json").read_text()
    other = run_kfa([*args[:-1], "seed=5", f"hydra.sweep.dir={sweep}"], cwd=tmp_path, env=plugin_path)
    err = _lines(other.stderr)
    assert other.returncode == 2 and len(err) == 1, other.stderr[-3000:]
    assert err[0].startswith(f"kfa: error: hydra.sweep.dir={sweep}: holds a different sweep")
    assert (sweep / "sweep.json").read_text() == before and _jobs(sweep) == jobs


def _newest_readable(train: Path) -> int:
    import torch

    for ckpt in sorted(train.glob("model_*.pt"), key=lambda p: int(p.stem.split("_")[1]), reverse=True):
        try:
            torch.load(ckpt, map_location="cpu", weights_only=False)
            return int(ckpt.stem.split("_")[1])
        except Exception:
            continue
    raise AssertionError(f"no readable checkpoint in {train}")


def test_a_killed_sweep_resumes_where_it_stopped(tmp_path):
    sweep = tmp_path / "sweep"
    iters = 10
    args = ["-m", *SMOKE, "seed=0,1,2", f"algo.max_iterations={iters}", f"hydra.sweep.dir={sweep}"]
    proc = subprocess.Popen([sys.executable, "-m", "kfa.run", *args], cwd=tmp_path, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, start_new_session=True, env=dict(os.environ))
    deadline = time.monotonic() + 300
    try:
        while time.monotonic() < deadline and proc.poll() is None:  # the second job has checkpoints
            second = list(sweep.glob("1_*/train/model_3.pt")) if sweep.is_dir() else []
            if second:
                break
            time.sleep(0.05)
        assert proc.poll() is None, proc.stderr.read()[-3000:]
        assert second, "the second job never wrote model_3.pt"
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    jobs = _jobs(sweep)
    assert len(jobs) == 2 and (jobs[0] / "metrics.json").is_file() and not (jobs[1] / "metrics.json").exists()
    done0 = (jobs[0] / "metrics.json").read_bytes()
    last = _newest_readable(jobs[1] / "train")
    newest = max(int(p.stem.split("_")[1]) for p in (jobs[1] / "train").glob("model_*.pt"))
    (jobs[1] / "train" / f"model_{newest + 1}.pt").write_bytes(b"half a checkpoint")  # cut off by the kill
    assert last < iters - 1

    res = run_kfa(args, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "3 jobs: 2 done, 0 failed, 1 skipped" in res.stderr
    jobs = _jobs(sweep)
    assert len(jobs) == 3 and all((j / "metrics.json").is_file() for j in jobs)
    assert (jobs[0] / "metrics.json").read_bytes() == done0 and _status(jobs[0])["status"] == "skipped"
    m1 = json.loads((jobs[1] / "metrics.json").read_text())
    assert m1["budget"]["resumed_from"] == last + 1 and m1["budget"]["iterations"] == iters
    assert _status(jobs[1])["resumed_from"] == f"train/model_{last}.pt"
    assert _iterations(jobs[1]) == list(range(iters))  # each iteration logged once, none lost to the kill
    assert (jobs[1] / "train" / f"model_{newest + 1}.pt.corrupt").is_file()
    assert (jobs[1] / "train" / f"model_{iters - 1}.pt").is_file()
    from omegaconf import OmegaConf

    assert OmegaConf.load(jobs[1] / "resolved_config.yaml").resume is None  # the sweep's config, as it was set
    m2 = json.loads((jobs[2] / "metrics.json").read_text())
    assert m2["budget"]["resumed_from"] is None and m2["seed"] == 2
    assert [json.loads((j / "metrics.json").read_text())["seed"] for j in jobs] == [0, 1, 2]

    (jobs[2] / "metrics.json").unlink()  # killed after training, during the evaluation: nothing left to train
    res = run_kfa(args, cwd=tmp_path)
    assert res.returncode == 0 and "3 jobs: 1 done, 0 failed, 2 skipped" in res.stderr, res.stderr[-3000:]
    again = json.loads((jobs[2] / "metrics.json").read_text())
    assert again["trials"] == m2["trials"] and again["budget"]["resumed_from"] == iters
    assert not (jobs[2] / f"model_{iters - 1}.pt").exists() and _iterations(jobs[2]) == list(range(iters))


def test_job_output_prefixes_lines_and_restores_the_console_after_each_job(monkeypatch):
    """As under the basic launcher: jobs one after another in one process, a console log handler
    made before them; each job's lines carry its own prefix alone."""
    import io
    import logging

    from kfa.launch.sweep_output import prefixed_output

    out = io.StringIO()
    monkeypatch.setattr(sys, "stdout", out)
    handler = logging.StreamHandler(sys.stdout)
    logger = logging.getLogger("kfa.test_sweep_output")
    logger.addHandler(handler)
    try:
        for num in (0, 1):
            with prefixed_output(f"[job {num}] "):
                logger.warning("a record\nover two lines")
                print("partial", end="")
                print(" line")
                print("no line end", end="")
    finally:
        logger.removeHandler(handler)
    assert handler.stream is out and sys.stdout is out
    assert out.getvalue().splitlines() == [f"[job {n}] {text}" for n in (0, 1) for text in
                                           ("a record", "over two lines", "partial line", "no line end")]
