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


def test_a_folder_that_is_not_a_run_is_one_line(tmp_path):
    (tmp_path / "empty").mkdir()
    for bad in (tmp_path / "missing", tmp_path / "empty"):
        res = collect("--out", tmp_path / "out", bad, cwd=tmp_path)
        assert res.returncode != 0 and len(res.stderr.strip().splitlines()) == 1, res.stderr
        assert str(bad) in res.stderr
