"""experiments/cpu_long/collect.py on the study's committed run folders (real metrics logs and
evaluations): each table row is what its evaluation's metrics.json says, a warm-started run names
its first stage, and a bad folder is one line."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from conftest import REPO

RUNS = REPO / "experiments" / "cpu_long" / "runs" / "kfa969_single_leg_stance_qpos"
COLLECT = REPO / "experiments" / "cpu_long" / "collect.py"


def collect(*args, cwd) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(COLLECT), *map(str, args)], cwd=cwd, capture_output=True, text=True,
                          timeout=300)


def section(md: str, run: str) -> str:
    return md.split(f"## {run}\n", 1)[1].split("\n## ", 1)[0]


@pytest.mark.skipif(not (RUNS / "two_stage_hoist_s0").is_dir(), reason="the study's run folders are not in this checkout")
def test_the_tables_are_the_evaluations_and_a_warm_start_is_named(tmp_path):
    res = collect("--out", tmp_path, RUNS / "baseline_s0", RUNS / "two_stage_hoist_s0", cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    md = (tmp_path / "results.md").read_text()
    out = json.loads((tmp_path / "results.json").read_text())
    assert {p.name for p in tmp_path.glob("*_curves.png")} == {"baseline_s0_curves.png", "two_stage_hoist_s0_curves.png"}
    for run, quarter, final in (("two_stage_hoist_s0", 750, "two_stage_hoist_s0"),
                                ("baseline_s0", 1500, "baseline_s0_part2")):
        m = json.loads((RUNS / f"{run}_eval_{quarter}" / "metrics.json").read_text())
        row = next(e for e in out[run]["evaluations"] if e["iteration"] == quarter)
        assert (row["successes"], row["tracked_s"]) == (m["successes"], pytest.approx(m["mean_tracked_s"]))
        assert f"| {quarter} | {quarter * 512 * 24 / 1e6:.1f} | {m['mean_tracked_s']:.2f} | {m['successes']}/6 |" \
            in section(md, run)
        last = json.loads((RUNS / final / "metrics.json").read_text())
        assert out[run]["evaluations"][-1]["successes"] == last["successes"]
    assert "Warm-started from baseline_s0's model_1500.pt" in section(md, "two_stage_hoist_s0")
    assert "Warm-started" not in section(md, "baseline_s0")
    assert "target 5.4 reached" in section(md, "baseline_s0")  # 6/6 of the whole 15.66 s clip


@pytest.mark.skipif(not (RUNS / "recover_tracking_first_s0_eval_2999").is_dir(),
                    reason="the study's run folders are not in this checkout")
def test_a_re_evaluation_of_the_final_checkpoint_stands_in_and_shows_how_far_up_the_trials_got(tmp_path):
    """The final checkpoint's re-evaluation (<run>_eval_2999, by a kfa.eval that records the smallest
    shoulder gaps) replaces the run's own evaluation in the table, once; its numbers are the same."""
    run = "recover_tracking_first_s0"
    res = collect("--out", tmp_path, RUNS / run, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    evals = json.loads((tmp_path / "results.json").read_text())[run]["evaluations"]
    assert [e["iteration"] for e in evals] == [750, 1500, 2250, 3000]  # 2999 is the final, not a fifth row
    again = json.loads((RUNS / f"{run}_eval_2999" / "metrics.json").read_text())
    own = json.loads((RUNS / f"{run}_part2" / "metrics.json").read_text())
    assert "median_min_shoulder_gap_m" not in own["recovery"] and again["mean_tracked_s"] == own["mean_tracked_s"]
    gap, rose = again["recovery"]["median_min_shoulder_gap_m"], again["recovery"]["reached_tau_h"]
    assert (evals[-1]["min_gap_m"], evals[-1]["reached_tau_h"]) == (gap, rose)
    assert f"| 3000 | 36.9 | {own['mean_tracked_s']:.2f} | 0/6 | {own['e_mpboe']:.1f} | 0/16 | 0/16 | {rose}/16 | {gap:.2f} |" \
        in section((tmp_path / "results.md").read_text(), run)


@pytest.mark.skipif(not (RUNS / "recover_fastsac_share_s0_eval_9000").is_dir(),
                    reason="the study's run folders are not in this checkout")
def test_a_stopped_fast_sac_row_counts_vectorised_steps_of_all_its_envs(tmp_path):
    """The FastSAC row's first part was stopped before its own evaluation (seen here without the part it
    was resumed into): its checkpoints count vectorised steps (one transition per env each), so 9000 of
    them at 256 envs are 2.3 M env-steps (from its resolved config, not PPO's envs x steps per
    iteration), and the evaluation of its newest checkpoint is the last row."""
    run = "recover_fastsac_share_s0"
    assert not (RUNS / run / "metrics.json").exists()
    stopped = tmp_path / "runs"
    stopped.mkdir()
    for folder in [RUNS / run, *RUNS.glob(f"{run}_eval_*")]:
        (stopped / folder.name).symlink_to(folder, target_is_directory=True)
    res = collect("--out", tmp_path, stopped / run, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    md = section((tmp_path / "results.md").read_text(), run)
    assert "| checkpoint (vectorised step) |" in md and " vectorised steps, " in md
    evals = json.loads((tmp_path / "results.json").read_text())[run]["evaluations"]
    newest = max(int(p.stem.split("_")[1]) for p in (RUNS / run / "train").glob("model_*.pt"))
    assert [e["iteration"] for e in evals] == [9000, 18000, 27000, newest]
    for e in evals:
        m = json.loads((RUNS / f"{run}_eval_{e['iteration']}" / "metrics.json").read_text())
        assert e["env_steps"] == e["iteration"] * 256
        assert f"| {e['iteration']} | {e['iteration'] * 256 / 1e6:.1f} | {m['mean_tracked_s']:.2f} | {m['successes']}/6 |" in md


@pytest.mark.skipif(not (RUNS / "recover_fastsac_share_s0_part2" / "metrics.json").is_file(),
                    reason="the study's run folders are not in this checkout")
def test_a_resumed_fast_sac_row_ends_with_its_own_evaluation(tmp_path):
    """Resumed into _part2, the FastSAC row ends with that part's own evaluation, after the stopped
    part's newest checkpoint, every row in vectorised steps of 256 envs."""
    run = "recover_fastsac_share_s0"
    res = collect("--out", tmp_path, RUNS / run, cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    md = section((tmp_path / "results.md").read_text(), run)
    own = json.loads((RUNS / f"{run}_part2" / "metrics.json").read_text())
    last = own["budget"]["env_steps"]  # FastSAC's budget counts vectorised steps
    evals = json.loads((tmp_path / "results.json").read_text())[run]["evaluations"]
    assert [e["iteration"] for e in evals] == [9000, 18000, 27000, 33000, last]
    assert all(e["env_steps"] == e["iteration"] * 256 for e in evals)
    assert f"{last} vectorised steps, {last * 256 / 1e6:.1f} M env-steps" in md
    assert f"| {last} | {last * 256 / 1e6:.1f} | {own['mean_tracked_s']:.2f} | {own['successes']}/6 |" in md


def test_a_folder_that_is_not_a_run_is_one_line(tmp_path):
    (tmp_path / "empty").mkdir()
    for bad in (tmp_path / "missing", tmp_path / "empty"):
        res = collect("--out", tmp_path / "out", bad, cwd=tmp_path)
        assert res.returncode != 0 and len(res.stderr.strip().splitlines()) == 1, res.stderr
        assert str(bad) in res.stderr


HAZARD = REPO / "experiments" / "cpu_long" / "tracking_hazard.py"


def hazard(*args, cwd) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(HAZARD), *map(str, args)], cwd=cwd, capture_output=True, text=True,
                          timeout=300)


@pytest.mark.skipif(not (RUNS / "recover_tracking_first_s0_part2").is_dir(),
                    reason="the study's run folders are not in this checkout")
def test_tracking_failures_per_second_come_from_the_training_logs(tmp_path):
    import gzip

    res = hazard("--out", tmp_path, "--at", 1000, RUNS / "baseline_s0", RUNS / "recover_tracking_first_s0", cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-2000:]
    md = (tmp_path / "tracking_hazard.md").read_text()
    assert (tmp_path / "tracking_hazard.png").stat().st_size > 10_000
    for run, kind, terms in (("baseline_s0", "", "anchor_height_error, anchor_gravity_error, body_height_error"),
                             ("recover_tracking_first_s0", "/tracking", "bad_tracking")):
        rows = [json.loads(line) for line in gzip.decompress((RUNS / run / "metrics.jsonl.gz").read_bytes()).splitlines()]
        window = [r for r in rows if 975 < r["iteration"] <= 1000]
        length = sum(r[f"Episode/length_s{kind}"] for r in window) / len(window)
        failed = 1 - sum(r[f"Episode_Termination/time_out{kind}"] for r in window) / len(window)
        line = next(x for x in md.splitlines() if x.startswith(f"| {run} ({terms}) | 1000 |"))
        cells = [c.strip() for c in line.split("|")[1:-1]]
        assert float(cells[3]) == pytest.approx(length, abs=0.005) and float(cells[4]) == pytest.approx(failed, abs=0.005)
        assert float(cells[5]) == pytest.approx(failed / length, abs=0.0005)
    # the resumed part joins the curve: the last row is the final iteration of _part2
    assert "| recover_tracking_first_s0 (bad_tracking) | 2999 |" in md


def test_tracking_hazard_on_a_folder_that_is_not_a_run_is_one_line(tmp_path):
    res = hazard("--out", tmp_path, tmp_path / "missing", cwd=tmp_path)
    assert res.returncode != 0 and len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert str(tmp_path / "missing") in res.stderr


@pytest.mark.parametrize("script", [COLLECT, HAZARD], ids=["collect", "tracking_hazard"])
def test_the_study_scripts_answer_help_and_name_an_unknown_option(tmp_path, script):
    run = lambda *a: subprocess.run([sys.executable, str(script), *map(str, a)], cwd=tmp_path,  # noqa: E731
                                    capture_output=True, text=True, timeout=120)
    res = run("--help")
    assert res.returncode == 0 and f"experiments/cpu_long/{script.name}" in res.stdout and not list(tmp_path.iterdir())
    res = run("--outt", tmp_path, tmp_path)
    assert res.returncode != 0 and len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert "unknown option --outt" in res.stderr
