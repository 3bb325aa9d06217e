"""algo=rsl_sac: rsl-rl's own SAC through OffPolicyRunner, end to end (compute=smoke: seconds each)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import torch

from conftest import REPO, compose, run_kfa

SAC = ["+experiment=ablation_beyondmimic", "compute=smoke", "algo=rsl_sac"]
QUICK = ["eval.video=false", "eval.recovery_trials=0"]


def _metrics(run_dir: Path) -> dict:
    return json.loads((run_dir / "metrics.json").read_text())


def _iterations(run_dir: Path) -> list[int]:
    return [json.loads(x)["iteration"] for x in (run_dir / "train" / "metrics.jsonl").read_text().splitlines()]


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    run_dir = tmp_path_factory.mktemp("sac") / "train"
    res = run_kfa([*SAC, "eval.video=true", f"hydra.run.dir={run_dir}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    return run_dir


@pytest.mark.slow
def test_run_trains_evaluates_and_writes_its_files(trained):
    m = _metrics(trained)
    assert m["algorithm"] == "rsl_sac" and m["num_trials"] == 2 and len(m["trials"]) == 2
    for key in ("success", "e_mpboe", "smoothness"):
        assert math.isfinite(m[key])
    budget = m["budget"]
    # smoke: 8 envs x 24 steps x 2 iterations; replay 1000 steps per env, no uniform warm-up
    assert budget["iterations"] == 2 and budget["total_env_steps"] == 2 * 24 * 8
    assert budget["replay_capacity"] == 1000 * 8 and budget["warmup_transitions"] == 0
    assert budget["gradient_updates"] == 2 * 64  # both iterations update
    assert (trained / "train" / "model_0.pt").is_file() and (trained / "train" / "model_1.pt").is_file()
    rows = [json.loads(x) for x in (trained / "train" / "metrics.jsonl").read_text().splitlines()]
    assert [r["iteration"] for r in rows] == [0, 1]
    assert all(math.isfinite(r["Loss/critic"]) and "Model/alpha" in r for r in rows)
    assert any("Episode_Reward/motion_relative_body_position" in r for r in rows)
    assert "train: iteration 2/2, mean reward" in (trained / "run.log").read_text()  # progress records
    assert (trained / "train_curves.png").stat().st_size > 1000 and (trained / "eval_trial0.gif").is_file()
    ckpt = torch.load(trained / "train" / "model_1.pt", weights_only=False)
    assert ckpt["iter"] == 1 and ckpt["num_env_steps"] == 2 * 24 and "target_critic_state_dict" in ckpt


@pytest.mark.slow
def test_resume_continues_at_the_next_iteration(trained, tmp_path):
    out = tmp_path / "resumed"
    res = run_kfa([*SAC, *QUICK, f"resume={trained}", "algo.max_iterations=3", f"hydra.run.dir={out}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    assert _iterations(out) == [2]
    ckpt = torch.load(out / "train" / "model_2.pt", weights_only=False)
    assert ckpt["iter"] == 2 and ckpt["num_env_steps"] == 3 * 24  # counters carried on from model_1.pt
    assert _metrics(out)["budget"]["resumed_from"] == 2


@pytest.mark.slow
def test_resume_with_nothing_left_to_train_says_so_and_keeps_the_checkpoint(trained, tmp_path):
    out = tmp_path / "nothing"
    res = run_kfa([*SAC, *QUICK, f"resume={trained}", "algo.max_iterations=2", f"hydra.run.dir={out}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    assert "already at algo.max_iterations=2; nothing to train" in res.stdout + res.stderr
    assert (out / "train" / "model_1.pt").is_file() and _metrics(out)["budget"]["iterations"] == 2


@pytest.mark.slow
def test_resume_from_a_ppo_checkpoint_is_refused_before_anything_is_written(tmp_path, smoke_run):
    out = tmp_path / "sac_from_ppo"
    res = run_kfa([*SAC, f"resume={smoke_run}", f"hydra.run.dir={out}"], cwd=REPO)  # smoke_run: an rsl_ppo run
    err = [line for line in res.stderr.splitlines() if line.strip()]
    assert res.returncode == 2 and len(err) == 1, res.stderr
    assert err[0].startswith("kfa: error: resume:")
    assert "model_1.pt is not an rsl_sac checkpoint (written by rsl_ppo: no target_critic_state_dict" in err[0]
    assert not out.exists()


@pytest.mark.slow
def test_resume_with_other_networks_is_refused_before_anything_is_written(trained, tmp_path):
    out = tmp_path / "mismatch"
    res = run_kfa([*SAC, f"resume={trained}", "compute.critic_hidden_dims=[16,16]", f"hydra.run.dir={out}"], cwd=REPO)
    err = [line for line in res.stderr.splitlines() if line.strip()]
    assert res.returncode == 2 and len(err) == 1 and "does not match this config's networks" in err[0], res.stderr
    assert not out.exists()


@pytest.mark.slow
def test_same_seed_same_evaluation_numbers(trained, tmp_path):
    out = tmp_path / "again"
    res = run_kfa([*SAC, f"hydra.run.dir={out}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    assert _metrics(out)["trials"] == _metrics(trained)["trials"]


@pytest.mark.slow
def test_exported_policy_onnx_evaluates_like_the_native_policy(trained, tmp_path):
    """The run's policy.onnx (kfa.training.export, from onnx_module) through algo=onnx_policy with the same
    motion and seed: the tracking trials equal the native SAC policy's."""
    assert (trained / "policy.onnx").is_file()
    back = tmp_path / "onnx"
    res = run_kfa(["+experiment=ablation_beyondmimic", "compute=smoke", "algo=onnx_policy",
                   f"algo.path={trained / 'policy.onnx'}", *QUICK, f"hydra.run.dir={back}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    a, b = _metrics(trained), _metrics(back)
    assert b["algorithm"] == "onnx_policy" and len(a["trials"]) == len(b["trials"]) == 2
    for ta, tb in zip(a["trials"], b["trials"]):
        assert ta["failed_at_frame"] == tb["failed_at_frame"] and ta["success"] == tb["success"]
        for key in ("tracked_s", "e_mpboe", "smoothness"):
            assert abs(ta[key] - tb[key]) <= 1e-5, (key, ta[key], tb[key])


@pytest.mark.slow
def test_wall_clock_budget_stops_after_a_logged_and_saved_iteration(tmp_path):
    out = tmp_path / "budget"
    res = run_kfa([*SAC, *QUICK, "algo.max_iterations=50", "algo.max_time_s=0.001", "eval.num_trials=1",
                   f"hydra.run.dir={out}"], cwd=REPO)
    assert res.returncode == 0, res.stderr[-3000:]
    assert _iterations(out) == [0] and (out / "train" / "model_0.pt").is_file()
    assert not (out / "train" / "model_1.pt").exists()
    budget = _metrics(out)["budget"]
    assert budget["iterations"] == 1 and budget["ran"]["max_iterations"] == 50
    assert "algo.max_time_s=0.001 s spent after iteration 1 of 50" in (out / "run.log").read_text()


def test_policy_onnx_module_and_final_observations(tmp_path):
    """In one process: train one smoke iteration, then (a) ``onnx_module`` maps the raw policy
    observation to the same actions as ``policy()``, (b) evaluation actions are deterministic and
    inside the squashed range, (c) the replay holds the true pre-reset observation as the next
    observation of a finished episode, not the reset one."""
    from kfa.launch.app import seed_everything, setup
    from kfa.launch.schema import validate_config

    torch.set_num_threads(1)
    seed_everything(0)
    cfg = compose([*SAC, "algo.max_iterations=1"])
    ctx, algo = setup(validate_config(cfg), tmp_path / "run", progress=False)
    algo.train()
    assert ctx.training_env.final_obs
    env = ctx.make_env(num_envs=5, training=False)
    try:
        for _ in range(3):
            env.step(np.random.default_rng(0).uniform(-0.3, 0.3, (5, env.num_actions)))
        act = algo.policy()
        a = act(env)
        assert a.shape == (5, env.num_actions) and a.dtype == np.float64
        bound = algo.action_bounds(env)  # per joint: the farther joint limit from the default pose
        assert bound[env.robot.joint_names.index("left_ankle_roll_joint")] == pytest.approx(0.2618, abs=1e-3)
        assert np.array_equal(a, act(env)) and np.all(np.abs(a) <= bound + 1e-6)
        module = algo.onnx_module()
        x = torch.as_tensor(np.asarray(env.obs["policy"]), dtype=torch.float32)
        with torch.inference_mode():
            b = module(x).numpy()
        assert b.shape == a.shape and np.allclose(b, a, atol=1e-6)
    finally:
        env.close()
    storage = algo.runner.alg.storage
    n = storage.num_steps
    dones = storage.dones[: n - 1]
    steps, envs = torch.nonzero(dones, as_tuple=True)
    assert len(steps) > 0  # smoke episodes end within 24 steps (the robot falls)
    final = storage.next_observations["policy"][steps, envs]
    after_reset = storage.observations["policy"][steps + 1, envs]
    assert not torch.allclose(final, after_reset)
    # for steps that did not end an episode, the next observation is the next step's observation
    live_s, live_e = torch.nonzero(~dones, as_tuple=True)
    assert torch.equal(storage.next_observations["policy"][live_s, live_e],
                       storage.observations["policy"][live_s + 1, live_e])


def test_bad_parameters_fail_when_the_config_is_validated():
    from kfa.errors import ConfigError
    from kfa.registry import REGISTRY

    cfg = compose([*SAC, "+algo.runner.algorithm.replay_buffer_capacity=5000"])
    with pytest.raises(ConfigError, match=r"algo.runner.algorithm.replay_buffer_capacity: kfa sets it from "
                                          r"algo.replay_steps_per_env"):
        REGISTRY.named("algorithm", cfg.algo, "algo")
    cfg = compose([*SAC, "algo.replay_steps_per_env=10", "algo.warmup_steps_per_env=20"])
    with pytest.raises(ConfigError, match=r"algo.replay_steps_per_env: must be >= 1 and >= warmup_steps_per_env"):
        REGISTRY.named("algorithm", cfg.algo, "algo")
    cfg = compose([*SAC, "+algo.runner.actor.distribution_cfg.action_range=[-1,1]"])
    with pytest.raises(ConfigError, match=r"algo.runner.actor.distribution_cfg.action_range: kfa sets it from "
                                          r"algo.action_bound"):
        REGISTRY.named("algorithm", cfg.algo, "algo")
    cfg = compose([*SAC, "algo.max_time_s=0"])
    with pytest.raises(ConfigError, match=r"algo.max_time_s: must be > 0 \(s\), got 0"):
        REGISTRY.named("algorithm", cfg.algo, "algo")
