"""experiments/cpu_long/stand_value.py: discounted returns, critic values and GAE advantages of
episodes started fallen, under a run's own reward and terminations."""
import importlib.util
import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO

SCRIPT = REPO / "experiments" / "cpu_long" / "stand_value.py"


def _module():
    spec = importlib.util.spec_from_file_location("stand_value", SCRIPT)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _script(args: list[str], cwd) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPT), *args], cwd=cwd, capture_output=True, text=True, timeout=900)


def _run(reward, value, alive, end) -> dict:
    return {"reward": np.array(reward, dtype=float), "value": np.array(value, dtype=float),
            "alive": np.array(alive, dtype=bool), "end": np.array(end, dtype=object)}


def test_returns_to_go_discount_each_episode_to_its_end():
    sv = _module()
    g = sv.returns_to_go(np.array([[1.0, 2.0], [1.0, 0.0], [1.0, 0.0]]), 0.5)
    assert np.allclose(g[:, 0], [1.75, 1.5, 1.0]) and np.allclose(g[:, 1], [2.0, 0.0, 0.0])


def test_gae_bootstraps_time_outs_and_not_terminations():
    sv = _module()
    # two one-step episodes with the same reward and value: one terminated, one timed out
    run = _run([[1.0, 1.0]], [[4.0, 4.0]], [[True, True]], ["terminated", "time-out"])
    adv = sv.gae(run, 0.9, 0.95)
    assert np.allclose(adv[0], [1.0 - 4.0, 1.0 + 0.9 * 4.0 - 4.0])


def test_gae_with_lambda_one_and_a_zero_critic_is_the_return():
    sv = _module()
    reward = [[1.0, -2.0], [0.5, 3.0], [2.0, 0.0]]
    alive = [[True, True], [True, True], [True, False]]
    run = _run(reward, np.zeros((3, 2)), alive, ["terminated", "terminated"])
    masked = np.array(reward) * np.array(alive)
    assert np.allclose(sv.gae(run, 0.9, 1.0), sv.returns_to_go(masked, 0.9) * np.array(alive))


def test_gae_with_lambda_zero_is_the_td_error():
    sv = _module()
    value = [[1.0], [2.0], [3.0]]
    run = _run([[0.5], [0.5], [0.5]], value, [[True], [True], [True]], ["terminated"])
    assert np.allclose(sv.gae(run, 0.9, 0.0)[:, 0], [0.5 + 0.9 * 2 - 1, 0.5 + 0.9 * 3 - 2, 0.5 - 3])


@pytest.mark.parametrize("case", ["no_row", "no_target", "not_a_checkpoint", "per_share", "lam",
                                  "no_progress"])
def test_bad_input_ends_in_one_line_and_writes_nothing(case, smoke_run, tmp_path):
    plain = tmp_path / "plain.npz"
    np.savez(plain, qpos=np.zeros((2, 36)))
    text = tmp_path / "text.pt"
    text.write_text("not a checkpoint\n")
    args, expect = {"no_row": ([str(tmp_path), "zero"], "not a kfa run folder"),
                    "no_target": ([str(smoke_run), str(tmp_path / "none.pt")], "no such checkpoint"),
                    "not_a_checkpoint": ([str(smoke_run), str(text), "--starts", "late"], "not a readable torch checkpoint"),
                    "per_share": ([str(smoke_run), "zero", "--per-share", "0"], "--per-share must be"),
                    "lam": ([str(smoke_run), "zero", "--lam", "1.5"], "--lam must be in [0, 1]"),
                    "no_progress": ([str(smoke_run), "zero", "--starts", "late", "--states", str(plain)],
                                    "no 'progress' array")}[case]
    res = _script([*args, "--out", str(tmp_path / "v.md")], tmp_path)
    last = res.stderr.strip().splitlines()[-1]
    assert res.returncode != 0 and expect in last and "Traceback" not in res.stderr
    assert not list(tmp_path.glob("v.*"))


def test_returns_and_values_of_fallen_starts(smoke_run, tmp_path):
    ckpt = sorted((smoke_run / "train").glob("model_*.pt"))[-1]
    out = tmp_path / "value.md"
    res = _script([str(smoke_run), "zero", str(ckpt), f"sample:{ckpt}", "--critic", str(ckpt),
                   "--starts", "lying", "late", "--per-share", "3", "--time", "0.4", "--out", str(out)], tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    record = json.loads(out.with_suffix(".json").read_text())
    name = f"{smoke_run.name}/{ckpt.name}"
    assert list(record["results"]) == ["lying", "late"]
    for per in record["results"].values():
        assert list(per) == ["zero action", name, f"{name} (sampled)"]
        v0 = [per[k]["V0"] for k in per]
        assert all(len(v) == 3 for v in v0) and v0[0] == v0[1] == v0[2]  # one critic, the same start states
        assert per[name]["G0"] != per[f"{name} (sampled)"]["G0"]  # the sampled actions' noise changes the returns
        for s in per.values():
            assert 0 < s["length_s"] <= 0.4 + 1e-9 and np.isfinite(s["G0_mean"])
    assert name in out.read_text() and "γ = 0.99" in out.read_text()
