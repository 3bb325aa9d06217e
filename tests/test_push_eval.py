"""Push robustness evaluation (``eval.push``): velocity pushes at given times and magnitudes, on
real MuJoCo with the bare robot replaying the reference; config errors; the sweep's bad input."""

from __future__ import annotations

import json

import pytest

from kfa.errors import ConfigError
from kfa.evaluation.config import EvalConfig, PushEvalConfig
from kfa.evaluation.protocol import evaluate, format_table
from kfa.evaluation.push import plot_push


def replay(env):
    return (env.state.ref_joint_pos - env.robot.default_joint_pos) / env.action_scale


def _factory(make_env, made):
    def factory(n, s):
        env = make_env(["init_state.scale=%s" % s], num_envs=n, training=False)
        made.append(env)
        return env

    return factory


def test_a_zero_push_gives_the_no_push_metrics_and_a_large_push_falls_earlier(make_env, tmp_path):
    made = []
    push = PushEvalConfig(magnitudes=[0.0, 3.0], times_s=[0.2], directions_deg=[0.0, 180.0], window_s=0.5)
    m = evaluate(_factory(make_env, made), replay, EvalConfig(num_trials=1, recovery_trials=0, push=push), progress=False)
    assert all(e.events is None for e in made)  # evaluation envs: no domain randomisation
    p = m["push"]
    trial0 = m["trials"][0]  # exactly on the reference, no push: the bare robot falls after about 1.2 s
    assert not trial0["success"] and trial0["failed_at_frame"] is not None
    zero = [t for t in p["trials"] if t["magnitude_mps"] == 0.0]
    big = [t for t in p["trials"] if t["magnitude_mps"] == 3.0]
    assert len(zero) == len(big) == 2 and {t["direction_deg"] for t in big} == {0.0, 180.0}
    for t in zero:
        for key in ("success", "tracked_s", "e_mpboe", "smoothness"):
            assert t[key] == trial0[key], key
        assert t["failed_at_s"] == pytest.approx(trial0["tracked_s"] + 0.02)
    for t in big:  # pushed at 0.2 s with 3 m/s: falls well before the unpushed replay, within the window
        assert t["failed_after_push_s"] is not None and t["tracked_s"] < trial0["tracked_s"] - 0.2
        assert not t["recovered"] and not t["failed_before_push"] and t["peak_pos_error_m"] > 0.3
    rows = {r["magnitude_mps"]: r for r in p["per_magnitude"]}
    assert rows[0.0]["recovered"] == 2 and rows[3.0]["recovered"] == 0 and rows[3.0]["successes"] == 0
    assert rows[3.0]["mean_tracked_s"] < rows[0.0]["mean_tracked_s"]
    assert p["times_s"] == [pytest.approx(0.2)] and p["window_s"] == pytest.approx(0.5)
    table = format_table([("replay", m)], budget="test")
    assert "Push trials of replay" in table and "| 3 | 0/2 | 0/2 |" in table and "| 0 | 0/2 | 2/2 |" in table
    plot_push(p, tmp_path / "push.png", "test")
    assert (tmp_path / "push.png").stat().st_size > 0
    assert json.dumps(p)


def test_no_magnitudes_no_push_trials_and_times_past_the_clip_are_skipped(make_env):
    made = []
    m = evaluate(_factory(make_env, made), replay, EvalConfig(num_trials=1, recovery_trials=0, max_frames=5),
                 progress=False)
    assert "push" not in m and len(made) == 1
    cfg = EvalConfig(num_trials=1, recovery_trials=0, max_frames=5, push=PushEvalConfig(magnitudes=[1.0], times_s=[3.0]))
    with pytest.warns(UserWarning, match="eval.push.times_s"):
        m = evaluate(_factory(make_env, made), replay, cfg, progress=False)
    assert "skipped" in m["push"]


@pytest.mark.parametrize("push,key", [
    ({"magnitudes": [0.5, "strong"]}, "eval.push.magnitudes"),
    ({"magnitudes": [-1.0]}, "eval.push.magnitudes"),
    ({"magnitudes": [1.0], "times_s": "soon"}, "eval.push.times_s"),
    ({"magnitudes": [1.0], "window_s": 0}, "eval.push.window_s"),
    ({"magnitude": [1.0]}, "eval.push"),
])
def test_bad_push_config_is_one_line_naming_the_key(push, key):
    from kfa.registry import validate_params

    with pytest.raises(ConfigError) as err:
        validate_params(EvalConfig, {"push": push}, "eval")
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith(key), msg


def test_push_config_composes_with_hydra():
    from conftest import compose
    from kfa.registry import validate_params

    cfg = compose(["compute=smoke", "eval.push.magnitudes=[0,0.5,1]", "eval.push.times_s=[1.5]"])
    e = validate_params(EvalConfig, cfg.eval, "eval")
    assert e.push.magnitudes == [0.0, 0.5, 1.0] and e.push.times_s == [1.5] and e.domain_rand is False
    assert compose(["compute=smoke"]).eval.push.magnitudes == []  # default: no push trials


@pytest.mark.parametrize("sweep", ["a,b", "0,-1", ","])
def test_bad_push_sweep_is_one_line(sweep, tmp_path, capsys, monkeypatch):
    from kfa.launch.eval import main

    monkeypatch.chdir(tmp_path)
    code = main([str(tmp_path), "--push-sweep", sweep])
    lines = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("kfa.eval: error: --push-sweep"), lines
    assert list(tmp_path.iterdir()) == []
