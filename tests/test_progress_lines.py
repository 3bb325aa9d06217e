"""The ``train:`` progress records in run.log (no terminal) show the values of the iteration or
env step they name: those of its ``train/metrics.jsonl`` row (compute=smoke runs)."""

import json
import math
import re
from pathlib import Path

import pytest

from conftest import REPO, run_kfa

pytestmark = pytest.mark.slow
QUICK = ["eval.video=false", "eval.plot=false", "eval.recovery_trials=0"]
RSL_LINE = re.compile(r"train: iteration (\d+)/\d+, mean reward (\S+), episode length (\S+) steps")
ETA = re.compile(r"train: .*, \d+ s, ETA (\d+ (?:s|min)|[\d.]+ h|–)$", re.M)
FAST_LINE = re.compile(r"train: env step (\d+)/\d+, \d+ updates, mean return (\S+), episode length (\S+) steps")


def _rows(run_dir: Path) -> dict[int, dict]:
    rows = [json.loads(x) for x in (run_dir / "train" / "metrics.jsonl").read_text().splitlines()]
    return {r["iteration"]: r for r in rows}


def _shown(row: dict) -> tuple[str, str]:
    nan = float("nan")
    return f"{row.get('Training/mean_reward', nan):.2f}", f"{row.get('Training/mean_episode_length', nan):.0f}"


def _check_rsl_lines(run_dir: Path, iterations: int) -> None:
    rows = _rows(run_dir)
    lines = RSL_LINE.findall((run_dir / "run.log").read_text())
    assert [int(n) for n, _, _ in lines] == list(range(1, iterations + 1))
    assert any(math.isfinite(r.get("Training/mean_reward", math.nan)) for r in rows.values())
    for n, reward, ep_len in lines:  # "iteration n/N" is the n-th iteration: row n - 1
        assert (reward, ep_len) == _shown(rows[int(n) - 1]), f"iteration {n}"
    etas = ETA.findall((run_dir / "run.log").read_text())
    assert len(etas) == iterations and etas[-1] == "0 s"  # nothing left after the last


def test_rsl_ppo_progress_shows_the_iteration_it_names(smoke_run):
    _check_rsl_lines(smoke_run, 2)


def test_rsl_sac_progress_shows_the_iteration_it_names(tmp_path):
    out = tmp_path / "sac"
    res = run_kfa(["+experiment=ablation_beyondmimic", "compute=smoke", "algo=rsl_sac", "algo.max_iterations=3",
                   *QUICK, f"hydra.run.dir={out}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    _check_rsl_lines(out, 3)


def test_fast_sac_progress_at_a_logged_step_shows_that_step(tmp_path):
    out = tmp_path / "fast"
    res = run_kfa(["+experiment=ablation_beyondmimic", "compute=smoke", "algo=fast_sac", "env.episode_length_s=0.3",
                   *QUICK, f"hydra.run.dir={out}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    rows = _rows(out)
    lines = {int(n): (r, e) for n, r, e in FAST_LINE.findall((out / "run.log").read_text())}
    assert sorted(lines) == list(range(1, 21)) and sorted(rows) == [5, 10, 15, 20]
    assert any(math.isfinite(r.get("Training/mean_reward", math.nan)) for r in rows.values())
    for step, row in rows.items():
        assert lines[step] == _shown(row), f"env step {step}"
    assert ETA.findall((out / "run.log").read_text())[-1] == "0 s"
