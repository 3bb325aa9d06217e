"""``python -m kfa.compare``: real run folders (a two-seed smoke sweep of ``python -m kfa.run``) and
study folders assembled from the real ablation metrics in ``experiments/ablation/default/``."""

from __future__ import annotations

import csv
import json
import shutil
import statistics
import subprocess
from pathlib import Path

import pytest
import yaml

from conftest import REPO, run_kfa
from warm_process import run_module
from kfa.compare.__main__ import main

REAL = REPO / "experiments" / "ablation" / "default"
ROWS = ["ablation_beyondmimic", "ablation_feet_slip_w3", "ablation_feet_slip_w5", "ablation_recover", "kfa"]
OUTPUTS = ("compare.md", "compare.csv", "compare.png")


def compare_cli(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess:
    return run_module("kfa.compare", args, cwd, timeout=120)


def rows_of(out: Path) -> dict[str, dict[str, str]]:
    with open(out / "compare.csv", newline="") as f:
        return {r["group"]: r for r in csv.DictReader(f)}


def md_row(out: Path, label: str) -> list[str]:
    for line in (out / "compare.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip("|").split("|")]
        if line.startswith("|") and cells[0] in (label, f"**{label}** (baseline)"):
            return cells
    raise AssertionError(f"no row {label!r} in compare.md")


def read_json(path: Path) -> dict:
    return json.loads(path.read_text())


def edit_json(path: Path, edit) -> None:
    data = read_json(path)
    edit(data)
    path.write_text(json.dumps(data))


def real_metrics(row: str) -> list[dict]:
    return [read_json(p) for p in sorted(REAL.glob(f"{row}_s*_metrics.json"))]


@pytest.fixture(scope="module")
def sweep(tmp_path_factory) -> Path:
    """A real multirun sweep, Hydra's default layout: <sweep>/multirun.yaml, <sweep>/0/, <sweep>/1/."""
    sweep = tmp_path_factory.mktemp("compare") / "sweep"
    res = run_kfa(["-m", "+experiment=ablation_beyondmimic", "compute=smoke", "seed=0,1", "eval.video=false",
                   f"hydra.sweep.dir={sweep}", "hydra.sweep.subdir=${hydra.job.num}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    return sweep


@pytest.fixture(scope="module")
def study(sweep, tmp_path_factory) -> Path:
    """Run folders <row>_s<seed>/ of the real ablation results: their metrics.json, the smoke run's
    resolved_config.yaml (run_name and seed set to the row's) and provenance.json."""
    config = yaml.safe_load((sweep / "0" / "resolved_config.yaml").read_text())
    root = tmp_path_factory.mktemp("study")
    for row in ROWS:
        for m in real_metrics(row):
            run = root / f"{row}_s{m['seed']}"
            run.mkdir()
            (run / "metrics.json").write_text(json.dumps(m))
            (run / "resolved_config.yaml").write_text(yaml.safe_dump({**config, "run_name": row, "seed": m["seed"]}))
            shutil.copy(sweep / "0" / "provenance.json", run / "provenance.json")
    return root


@pytest.fixture
def copy(study, tmp_path) -> Path:
    """A private copy of the study to edit."""
    return Path(shutil.copytree(study, tmp_path / "study"))


def test_sweep_folder_groups_the_seeds_and_writes_into_the_current_directory(sweep, tmp_path):
    assert (sweep / "multirun.yaml").is_file() and (sweep / "0" / "metrics.json").is_file()
    res = compare_cli(sweep, cwd=tmp_path)  # no --out: the current directory
    assert res.returncode == 0, res.stderr
    ms = [read_json(sweep / j / "metrics.json") for j in ("0", "1")]
    row = rows_of(tmp_path)["ablation_beyondmimic"]
    assert len(rows_of(tmp_path)) == 1 and row["seeds"] == "2" and row["seed_list"] == "0 1"
    e = [m["e_mpboe"] for m in ms]
    assert float(row["e_mpboe_mean"]) == pytest.approx((e[0] + e[1]) / 2)
    assert float(row["e_mpboe_std"]) == pytest.approx(abs(e[0] - e[1]) / 2)  # population std of two values
    assert int(row["successes"]) == sum(m["successes"] for m in ms)
    assert int(row["trials"]) == sum(m["num_trials"] for m in ms) == 4
    assert int(row["recovered"]) == sum(m["recovery"]["recovered"] for m in ms)
    assert int(row["recovery_trials"]) == sum(m["recovery"]["num_trials"] for m in ms)
    assert int(row["stood"]) == sum(m["recovery"]["stood"] for m in ms)
    gaps = [t["min_shoulder_gap_m"] for m in ms for t in m["recovery"]["trials"]]
    assert len(gaps) == sum(m["recovery"]["num_trials"] for m in ms)
    assert float(row["median_min_shoulder_gap_m"]) == pytest.approx(statistics.median(gaps))
    assert md_row(tmp_path, "ablation_beyondmimic")[9] == f"{statistics.median(gaps):.2f}"
    assert row["budget"].startswith("compute=smoke, 2 iterations") and row["flags"] == ""
    for name in OUTPUTS:
        assert (tmp_path / name).is_file()
    assert (tmp_path / "compare.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "| ablation_beyondmimic | 2 |" in res.stdout and "compare.png" in res.stdout
    assert not list(tmp_path.glob(".compare*"))  # no temporary files left


def test_real_ablation_rows_pool_seeds_as_table_3(study, tmp_path, capsys):
    assert main([str(study), "--out", str(tmp_path)]) == 0
    table = capsys.readouterr().out
    assert list(rows_of(tmp_path)) == ROWS  # one row per experiment, in folder order
    for row in ROWS:
        ms = real_metrics(row)
        cells = md_row(tmp_path, row)
        for i, key, digits in ((2, "e_mpboe", 2), (4, "smoothness", 3), (5, "mean_tracked_s", 2)):
            v = [m[key] for m in ms]
            assert cells[i] == f"{statistics.fmean(v):.{digits}f} ± {statistics.pstdev(v):.{digits}f}", (row, key)
        assert cells[1] == str(len(ms))
        assert cells[3] == f"{sum(m['successes'] for m in ms)}/{sum(m['num_trials'] for m in ms)}"
        assert cells[6] == f"{sum(m['recovery']['recovered'] for m in ms)}/{sum(m['recovery']['num_trials'] for m in ms)}"
        stood = [m["recovery"].get("stood") for m in ms]
        n_rec = sum(m['recovery']['num_trials'] for m in ms)
        assert cells[7] == ("—" if None in stood else f"{sum(stood)}/{n_rec}"), (row, cells[7])
        gaps = [t.get("min_shoulder_gap_m") for m in ms for t in m["recovery"].get("trials", [])]
        assert cells[9] == ("—" if None in gaps or not gaps else f"{statistics.median(gaps):.2f}"), (row, cells[9])
        assert "| " + " | ".join(cells) + " |" in table
    assert md_row(tmp_path, "ablation_beyondmimic")[3] == "13/18"  # the README's number, seeds 0-2
    has_contact = any("contact_phase" in m for row in ROWS for m in real_metrics(row))  # runs since evaluation gained it
    assert ("contact phase" in (tmp_path / "compare.md").read_text()) == has_contact
    notes = [line for line in table.splitlines() if line.startswith("note:")]
    # one budget, motion (s0 predates inputs.motion: its path names it) and commit; at most a note
    # that only some runs (evaluated after the metric existed) have a contact phase
    assert all("contact_phase value" in n for n in notes) and len(notes) == int(has_contact), notes


def test_baseline_adds_deltas_against_its_group(study, tmp_path):
    assert main([str(study), "--out", str(tmp_path), "--baseline", "ablation_beyondmimic"]) == 0
    rows = rows_of(tmp_path)
    base, kfa = real_metrics("ablation_beyondmimic"), real_metrics("kfa")
    mean = lambda ms, k: statistics.fmean(m[k] for m in ms)  # noqa: E731
    share = lambda ms: sum(m["successes"] for m in ms) / sum(m["num_trials"] for m in ms)  # noqa: E731
    assert float(rows["kfa"]["delta_e_mpboe"]) == pytest.approx(mean(kfa, "e_mpboe") - mean(base, "e_mpboe"))
    assert float(rows["kfa"]["delta_tracked_s"]) == pytest.approx(mean(kfa, "mean_tracked_s") - mean(base, "mean_tracked_s"))
    assert float(rows["kfa"]["delta_success_share"]) == pytest.approx(share(kfa) - share(base)) == pytest.approx(-13 / 18)
    assert rows["ablation_beyondmimic"]["baseline"] == "1" and float(rows["ablation_beyondmimic"]["delta_e_mpboe"]) == 0
    cells = md_row(tmp_path, "kfa")
    assert f"{mean(kfa, 'e_mpboe') - mean(base, 'e_mpboe'):+.2f}" in cells and "-72.2 pp" in cells
    assert md_row(tmp_path, "ablation_beyondmimic")[0] == "**ablation_beyondmimic** (baseline)"


def test_runs_without_metrics_are_listed_as_missing(copy, tmp_path, capsys):
    (copy / "kfa_s2" / "metrics.json").unlink()  # a crashed seed
    crashed = copy / "sweep" / "0"  # a whole group that crashed
    crashed.mkdir(parents=True)
    config = yaml.safe_load((copy / "kfa_s0" / "resolved_config.yaml").read_text())
    (crashed / "resolved_config.yaml").write_text(yaml.safe_dump({**config, "run_name": "kfa_crashed"}))
    (copy / "notes").mkdir()
    shutil.copy(copy / "kfa_s0" / "metrics.json", copy / "notes" / "metrics.json")  # not in a run folder
    assert main([str(copy), "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert f"ignored: {copy / 'notes' / 'metrics.json'} (no resolved_config.yaml beside it" in out
    assert md_row(tmp_path, "kfa")[1] == "2 (+1 missing)"
    assert md_row(tmp_path, "kfa_crashed")[1] == "0 (+1 missing)" and md_row(tmp_path, "kfa_crashed")[2] == "—"
    assert f"missing: kfa: 1 run folder(s) without metrics.json (crashed or still running): {copy / 'kfa_s2'}" in out
    assert f"missing: kfa_crashed: 1 run folder(s) without metrics.json (crashed or still running): {crashed}" in out
    assert rows_of(tmp_path)["kfa"]["missing_runs"] == "1" and rows_of(tmp_path)["kfa"]["seed_list"] == "0 1"
    res = compare_cli(copy, "--out", tmp_path / "again", "--baseline", "kfa_crashed")
    assert res.returncode == 2 and "--baseline kfa_crashed: the group has no metrics.json" in res.stderr
    # a sweep job that failed left error.txt (kfa.launch.sweep_job): listed as failed, with its one-line reason
    (crashed / "error.txt").write_text("KfaError: /no/clip.npz: no such motion file\nTraceback (most recent call last):\n")
    assert main([str(copy), "--out", str(tmp_path / "third")]) == 0
    out = capsys.readouterr().out
    assert f"failed: kfa_crashed: {crashed}: KfaError: /no/clip.npz: no such motion file" in out
    assert "missing: kfa_crashed" not in out and "missing: kfa: 1 run folder(s)" in out


def _commit(run: Path, commit: str) -> None:
    edit_json(run / "provenance.json", lambda p: p["kfa_git"].update(commit=commit, dirty=False))


def test_budget_motion_and_commit_differences_are_flagged(copy, tmp_path, capsys):
    for run in copy.glob("ablation_recover_s*"):
        edit_json(run / "metrics.json", lambda m: m["budget"].update(iterations=150, total_env_steps=921600))
    for run in copy.glob("ablation_feet_slip_w5_s*"):
        edit_json(run / "metrics.json", lambda m: m["inputs"]["motion"].update(sha256="0" * 64))
    for run in copy.glob("ablation_feet_slip_w3_s*"):
        _commit(run, "1" * 40)
    _commit(copy / "kfa_s1", "2" * 40)  # one seed of kfa from another commit
    assert main([str(copy), "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    flags = {k: set(filter(None, r["flags"].split("; "))) for k, r in rows_of(tmp_path).items()}
    assert flags == {"ablation_beyondmimic": set(), "ablation_feet_slip_w3": {"commit"},
                     "ablation_feet_slip_w5": {"motion"}, "ablation_recover": {"budget"},
                     "kfa": {"mixed commit", "commit"}}
    assert "note: the groups differ in budget" in out
    assert "compute=cpu, 150 iterations, 921600 env steps: ablation_recover  <- flagged" in out
    assert "note: the groups differ in motion" in out
    assert "(sha256 000000000000): ablation_feet_slip_w5  <- flagged" in out
    assert "1111111111: ablation_feet_slip_w3  <- flagged" in out
    assert "note: the runs of kfa differ in commit: " in out and "2222222222: kfa_s1 (seed 1)" in out
    assert md_row(tmp_path, "ablation_recover")[-1] == "budget"


def test_config_keys_missing_from_older_runs_do_not_split_a_group_across_commits(copy, tmp_path, capsys):
    old = copy / "kfa_s0"
    config = yaml.safe_load((old / "resolved_config.yaml").read_text())
    del config["algo"]["max_time_s"]  # a run from before algo.max_time_s existed
    (old / "resolved_config.yaml").write_text(yaml.safe_dump(config))
    _commit(old, "3" * 40)
    assert main([str(copy), "--out", str(tmp_path / "a")]) == 0
    assert rows_of(tmp_path / "a")["kfa"]["seeds"] == "3"
    assert "note: the runs of kfa record different config keys" in capsys.readouterr().out
    assert main([str(copy), "--out", str(tmp_path / "b"), "--strict"]) == 0
    assert {k: r["seeds"] for k, r in rows_of(tmp_path / "b").items() if r["run_name"] == "kfa"} == {
        "kfa": "2", "kfa [~algo.max_time_s]": "1"}
    _commit(old, read_json(copy / "kfa_s1" / "provenance.json")["kfa_git"]["commit"])  # same code: a real difference
    assert main([str(copy), "--out", str(tmp_path / "c")]) == 0
    assert "kfa [~algo.max_time_s]" in rows_of(tmp_path / "c")


def test_groups_differ_by_config_not_only_by_run_name(copy, tmp_path):
    for run in copy.glob("kfa_s*"):
        config = yaml.safe_load((run / "resolved_config.yaml").read_text())
        if run.name == "kfa_s2":
            config["reward"]["terms"]["action_rate"]["weight"] = -0.5
        config["resume"] = f"/elsewhere/{run.name}"  # per-run: only "resumed or not" groups
        (run / "resolved_config.yaml").write_text(yaml.safe_dump(config))
    assert main([str(copy), "--out", str(tmp_path)]) == 0
    rows = rows_of(tmp_path)
    assert rows["kfa"]["seed_list"] == "0 1" and rows["kfa [reward.terms.action_rate.weight=-0.5]"]["seed_list"] == "2"
    res = compare_cli(copy, "--out", tmp_path / "x", "--baseline", "kfa [reward.terms.action_rate.weight=-0.5]")
    assert res.returncode == 0, res.stderr
    assert "**kfa [reward.terms.action_rate.weight=-0.5]** (baseline)" in res.stdout


def test_contact_phase_column_when_metrics_have_it(copy, tmp_path):
    for run, overall in zip(sorted(copy.glob("kfa_s*")), (0.5, 0.7, 0.9)):
        edit_json(run / "metrics.json", lambda m: m.update(contact_phase={"overall": overall, "per_foot": {}}))
    assert main([str(copy), "--out", str(tmp_path), "--baseline", "kfa"]) == 0
    header = next(line for line in (tmp_path / "compare.md").read_text().splitlines() if line.startswith("| group"))
    column = [c.strip() for c in header.strip("|").split("|")].index("contact phase")
    assert md_row(tmp_path, "kfa")[column] == f"0.700 ± {statistics.pstdev([0.5, 0.7, 0.9]):.3f}"
    assert md_row(tmp_path, "ablation_recover")[column] == "—"
    assert float(rows_of(tmp_path)["kfa"]["contact_phase_mean"]) == pytest.approx(0.7)
    assert rows_of(tmp_path)["ablation_recover"]["delta_contact_phase"] == ""
    edit_json(copy / "kfa_s0" / "metrics.json", lambda m: m.update(contact_phase={"overall": "high"}))
    res = compare_cli(copy, "--out", tmp_path / "bad")
    assert res.returncode == 2 and "kfa_s0/metrics.json: 'contact_phase' is {'overall': 'high'}; expected null or " \
        "an object with number 'overall'" in res.stderr


def _break_json(study: Path) -> list[str]:
    (study / "kfa_s1" / "metrics.json").write_text('{"run_name": "kfa", ')
    return [str(study)]


def _other_metrics(study: Path) -> list[str]:
    (study / "kfa_s1" / "metrics.json").write_text(json.dumps({"run_name": "kfa", "seed": 1, "accuracy": 0.9}))
    return [str(study)]


def _other_run(study: Path) -> list[str]:
    edit_json(study / "kfa_s1" / "metrics.json", lambda m: m.update(run_name="ablation_recover"))
    return [str(study)]


def _empty(study: Path) -> list[str]:
    (study.parent / "empty" / "sub").mkdir(parents=True)
    (study.parent / "empty" / "notes.txt").write_text("no runs here")
    return [str(study), str(study.parent / "empty")]


@pytest.mark.parametrize("make, extra, expected", [
    (lambda s: [str(s / "nope")], [], r"study/nope: no such run or sweep folder"),
    (_empty, [], r"empty: no run folders below it; expected a kfa run folder"),
    (lambda s: [str(s / "kfa_s0" / "metrics.json")], [], "metrics.json: a file; expected a run folder"),
    (_break_json, [], "kfa_s1/metrics.json: not JSON (Expecting property name"),
    (_other_metrics, [], "kfa_s1/metrics.json: missing key(s) 'budget', 'successes', 'num_trials', 'e_mpboe', "
                         "'smoothness', 'mean_tracked_s'; expected a kfa run's metrics.json"),
    (_other_run, [], "kfa_s1: metrics.json is run 'ablation_recover' seed 1, resolved_config.yaml run 'kfa' seed 1"),
    (lambda s: [str(s)], ["--baseline", "beyondmimic"],
     "--baseline beyondmimic: no such group; expected one of ['ablation_beyondmimic', 'ablation_feet_slip_w3', "),
    (lambda s: [str(s)], ["--ignore", "algo.pth"], "--ignore algo.pth: no run has this config key"),
    (lambda s: [str(s)], ["--out", str(REPO / "README.md")], "README.md: a file; expected a folder"),
], ids=["no-such-path", "no-runs", "a-file", "not-json", "not-kfa-metrics", "files-of-two-runs", "unknown-baseline",
        "unknown-ignore-key", "out-is-a-file"])
def test_bad_input_is_one_line_exit_2_and_writes_nothing(copy, tmp_path, make, extra, expected):
    out = tmp_path / "out"
    res = compare_cli(*make(copy), "--out", out, *extra)
    assert res.returncode == 2, res.stdout + res.stderr
    assert res.stderr.count("\n") == 1 and res.stderr.startswith("kfa.compare: error: "), res.stderr
    assert expected in res.stderr
    assert res.stdout == "" and not out.exists()


def test_a_failing_output_leaves_no_partial_outputs(study, tmp_path):
    out = tmp_path / "out"
    (out / "compare.png").mkdir(parents=True)  # the PNG cannot replace a folder: the last write fails
    res = compare_cli(study, "--out", out)
    assert res.returncode == 2 and res.stderr.count("\n") == 1
    assert f"kfa.compare: error: {out / 'compare.png'}: cannot write (IsADirectoryError" in res.stderr
    assert sorted(p.name for p in out.iterdir()) == ["compare.png"]  # md and csv taken back, no temporaries
    (out / "compare.png").rmdir()
    nested = tmp_path / "new" / "deeper"
    assert main([str(study), "--out", str(nested)]) == 0  # --out is created when absent
    assert sorted(p.name for p in nested.iterdir()) == sorted(OUTPUTS)


def test_a_panel_of_zeros_writes_its_values_out(study, tmp_path):
    """The real ablation rows: no group recovers (0/48 each) and only the baseline succeeds
    (13/18); a zero bar is invisible, so its value is written on the axis."""
    from kfa.compare.collect import collect
    from kfa.compare.report import figure
    from kfa.compare.summary import summarize

    s = summarize(collect([study]).groups, None)
    fig = figure(s)
    panels = {ax.get_title(): ax for ax in fig.axes}
    recovery = [t.get_text() for t in panels["recovery share"].texts]
    assert recovery == [f"0/{r.recovery_trials}" for r in s.rows] and recovery[0] == "0/48"
    success = [t.get_text() for t in panels["success share"].texts]
    assert success == ["0/18"] * 4  # the four groups without a success; the baseline's 13/18 is a bar
    assert [t.get_text() for t in panels["E_mpboe (1e-2 rad)"].texts] == []  # every bar visible
    assert main([str(study), "--out", str(tmp_path)]) == 0 and (tmp_path / "compare.png").stat().st_size > 1000
