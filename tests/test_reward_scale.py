"""The reward-scale report: each term's mean contribution per second per episode kind over the
first iteration, and the terms that outweigh all positive terms together."""

import json
import re

import numpy as np
import pytest

from conftest import run_kfa
from kfa.training.reward_scale import RewardScaleProbe


def test_the_probe_averages_per_second_by_kind_and_flags_what_dominates():
    done = []
    probe = RewardScaleProbe(steps=2, dt=0.02, weights={"track": 1.0, "rate": -1.0, "small": -0.1},
                             on_done=done.append)
    rec = np.array([False, False, True])
    # per step and env: weighted reward · dt already applied
    assert probe.add_step({"track": np.array([0.02, 0.04, 0.0]), "rate": np.array([-0.01, -0.01, -0.06]),
                           "small": np.array([0.0, 0.0, -0.002])}, rec) is None
    metrics = probe.add_step({"track": np.array([0.02, 0.04, 0.0]), "rate": np.array([-0.01, -0.01, -0.06]),
                              "small": np.array([0.0, 0.0, -0.002])}, rec)
    report = done[0]
    assert report.env_steps == {"tracking": 4, "recovery": 2} and not probe.active
    assert report.per_second["tracking"] == pytest.approx({"track": 1.5, "rate": -0.5, "small": 0.0})
    assert report.per_second["recovery"] == pytest.approx({"track": 0.0, "rate": -3.0, "small": -0.1})
    assert report.dominant("tracking") == [] and report.dominant("recovery") == ["rate", "small"]
    assert metrics["RewardScale/recovery/rate"] == pytest.approx(-3.0)
    assert metrics["RewardScale/tracking/num_dominant"] == 0.0
    assert probe.finish() is report and len(done) == 1  # written once


@pytest.mark.slow
def test_a_run_writes_the_report_and_flags_a_penalty_made_to_dominate(tmp_path):
    out = tmp_path / "run"
    res = run_kfa(["+experiment=ablation_beyondmimic", "compute=smoke", "eval.video=false", "eval.num_trials=1",
                   "reward.terms.action_rate.weight=-200", f"hydra.run.dir={out}"], cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    table = (out / "reward_scale.md").read_text()
    rows = {m[0]: m[1:] for m in re.findall(r"^\| (\w+) \| (-?[\d.]+) \| ([^|]+) \|$", table, re.M)}
    assert rows["action_rate"][0] == "-200" and "**dominates**" in rows["action_rate"][1]
    flagged = [t for t, (_, cell) in rows.items() if "dominates" in cell]
    assert flagged == ["action_rate"], table
    warned = [line for line in (res.stdout + res.stderr).splitlines() if "reward scale:" in line]
    assert len(warned) == 1 and "action_rate" in warned[0] and "in tracking episodes under the initial policy" in warned[0]
    first = json.loads((out / "train" / "metrics.jsonl").read_text().splitlines()[0])
    assert first["iteration"] == 0
    assert first["RewardScale/tracking/action_rate"] == pytest.approx(float(rows["action_rate"][1].split()[0]), abs=1e-3)
    assert first["RewardScale/tracking/num_dominant"] == 1.0
    assert not any(k.startswith("RewardScale/recovery/") for k in first)  # tracking only: no recovery episodes
