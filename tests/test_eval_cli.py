"""``python -m kfa.eval``: re-evaluating a run folder, a checkpoint and an exported ONNX policy
without training, with overrides, into a new folder; bad targets and overrides."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pytest

from conftest import REPO
from warm_process import run_module

pytestmark = pytest.mark.slow


def kfa_eval(args: list, cwd: Path):
    return run_module("kfa.eval", args, cwd)


def digest(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def run(smoke_run):
    return smoke_run


def test_re_evaluation_reproduces_the_run_and_leaves_it_untouched(run, tmp_path):
    before = digest(run)
    res = kfa_eval([run], cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    assert digest(run) == before  # training results never touched
    outs = sorted(run.parent.glob(f"{run.name}_eval_*"))
    assert len(outs) == 1 and f"results in {outs[0]}" in res.stdout
    new, old = (json.loads((d / "metrics.json").read_text()) for d in (outs[0], run))
    for key in ("success", "e_mpboe", "smoothness", "mean_tracked_s", "trials", "contact_phase", "body_pos_error_m"):
        assert new[key] == old[key], key  # same seed and config: the same numbers on CPU
    assert new["evaluation_of"]["checkpoint"].endswith("train/model_1.pt")
    assert new["evaluation_of"]["training_run"] == str(run.resolve())
    assert new["budget"]["label"] == "compute=smoke, re-evaluated" and new["budget"]["iteration"] == 1
    assert (outs[0] / "eval_table.md").is_file() and (outs[0] / "resolved_config.yaml").is_file()
    assert not (outs[0] / "train").exists()


def test_overrides_a_checkpoint_and_another_clip(run, tmp_path):
    out = tmp_path / "more"
    clip = REPO / "kfa" / "assets" / "motions" / "default_horse_punch_single_leg.npz"
    res = kfa_eval([run / "train" / "model_0.pt", "eval.num_trials=3", "eval.max_frames=20", f"motion.path={clip}",
                    "--out", out], cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    m = json.loads((out / "metrics.json").read_text())
    assert m["num_trials"] == 3 and len(m["trials"]) == 3 and m["clip_frames"] == 21
    assert m["evaluation_of"]["checkpoint"].endswith("model_0.pt")
    assert m["evaluation_of"]["overrides"][0] == "eval.num_trials=3"


def test_an_exported_onnx_policy(run, tmp_path):
    out = tmp_path / "onnx"
    res = kfa_eval([run / "policy.onnx", "compute=smoke", "eval.video=false", "eval.num_trials=2", "--out", out],
                   cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    m = json.loads((out / "metrics.json").read_text())
    native = json.loads((run / "metrics.json").read_text())
    assert m["algorithm"] == "onnx_policy" and m["evaluation_of"]["checkpoint"] is None
    assert m["run_name"] == "eval_onnx_policy" and m["num_trials"] == 2
    assert abs(m["e_mpboe"] - native["e_mpboe"]) < 1e-3  # the export of the same policy (tests/test_export.py: 1e-5)
    assert m["inputs"]["motion"]["sha256"] == native["inputs"]["motion"]["sha256"]


@pytest.mark.parametrize("args,message", [
    (["{tmp}/nothing"], "no such run folder, checkpoint or ONNX policy"),
    (["{tmp}"], "not a kfa run folder (no resolved_config.yaml)"),
    (["{run}", "eval.num_trails=3"], "eval.num_trails: no such key in the run's resolved_config.yaml"),
    (["{run}", "eval.num_trials"], "eval.num_trials: expected key=value"),
    (["{run}", "--out", "{run}"], "exists; choose a new folder"),
    (["{run}", "motion.path=/no/clip.npz"], "/no/clip.npz"),
    (["{run}", "--reward-report", "kfa_paper,nonsense"], "unknown reward set 'nonsense'"),
    (["{run}", "--reward-report", "run,run"], "expected distinct comma-separated reward set names"),
])
def test_bad_targets_and_overrides_fail_in_one_line_and_write_nothing(run, tmp_path, args, message, capsys,
                                                                     monkeypatch):
    from kfa.launch.eval import main

    monkeypatch.chdir(tmp_path)
    before = sorted(p.name for p in run.parent.iterdir())
    code = main([a.format(tmp=tmp_path, run=run) for a in args])
    lines = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("kfa.eval: error:"), lines
    assert message in lines[0]
    assert sorted(p.name for p in run.parent.iterdir()) == before


def test_the_reward_report_counts_the_evaluated_steps_and_pays_a_motionless_robot_no_action_rate(tmp_path):
    """The zero action (no training) under the run's own reward set and kfa_paper: the tracking window
    holds exactly the tracked seconds of the trials, the action-rate terms pay 0 to constant actions,
    and a term present in both sets with the same settings pays the same."""
    from conftest import run_kfa
    from kfa.launch.eval import main

    run = tmp_path / "zero"
    res = run_kfa(["+experiment=kfa", "algo=zero_action", "compute=smoke", "eval.video=false",
                   f"hydra.run.dir={run}"], cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    assert main([str(run), "--reward-report", "run,kfa_paper,beyondmimic", "--out", str(tmp_path / "report")]) == 0
    report = json.loads((tmp_path / "report" / "reward_report.json").read_text())
    m = json.loads((tmp_path / "report" / "metrics.json").read_text())
    assert report["sets"] == ["run", "kfa_paper", "beyondmimic"]
    tracking, recovery = report["windows"]["tracking"], report["windows"]["recovery"]
    assert tracking["counted_s"] == pytest.approx(sum(t["tracked_s"] for t in m["trials"]))
    assert recovery["counted_s"] > 0
    for window in (tracking, recovery):
        assert window["per_second"]["kfa_paper"]["action_rate"] == 0.0
        assert window["per_second"]["run"] == window["per_second"]["kfa_paper"]  # experiment kfa: reward kfa_paper
        for term in ("motion_global_anchor_orientation", "motion_global_body_linear_velocity"):
            assert window["per_second"]["beyondmimic"][term] == pytest.approx(window["per_second"]["kfa_paper"][term])
    assert tracking["per_second"]["kfa_paper"]["motion_relative_body_position"] > 0
    text = (tmp_path / "report" / "reward_report.md").read_text()
    assert "| motion_relative_body_position |" in text and "## recovery" in text
