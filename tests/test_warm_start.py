"""``algo.init_from``: warm starts from a released holosoma FastSAC ONNX (import fidelity, the
checks that name a mismatched field) and from kfa runs; the critic warm-up and the frozen
normaliser at the learner."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch

from conftest import SHARED, compose, run_kfa
from kfa.errors import ConfigError

POLICY = SHARED / "policies" / "kfa969_single_leg_stance.onnx"
FINETUNE = ["+experiment=finetune_969", "compute=smoke"]


def released() -> Path:
    if not POLICY.is_file():
        pytest.skip(f"optional real data {POLICY} is not present")
    return POLICY


def setup_run(overrides: list[str], tmp_path: Path):
    from kfa.launch.app import setup
    from kfa.launch.schema import validate_config

    return setup(validate_config(compose(overrides)), tmp_path / "run", progress=False)


# -- the learner ------------------------------------------------------------------------------
def small_learner():
    from kfa.fastsac.agent import FastSacLearner
    from kfa.fastsac.config import LearnerConfig

    cfg = LearnerConfig(actor_hidden_dims=[16], critic_hidden_dims=[16], num_atoms=11)
    return FastSacLearner(cfg, 5, 7, 3, torch.ones(3), torch.zeros(3))


def batch(n: int = 32, updates: int = 4) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(0)
    r = lambda *s: torch.randn(updates, n, *s, generator=g)  # noqa: E731
    return {"obs": r(5), "next_obs": r(5), "critic_obs": r(7), "next_critic_obs": r(7), "actions": r(3).tanh(),
            "rewards": r(), "terminated": torch.zeros(updates, n, dtype=torch.bool)}


def test_a_critic_warm_up_moves_the_critics_and_neither_the_actor_nor_alpha():
    learner = small_learner()
    actor = {k: v.clone() for k, v in learner.actor.state_dict().items()}
    critic = {k: v.clone() for k, v in learner.critics.state_dict().items()}
    alpha = learner.log_alpha.detach().clone()
    learner.freeze_policy = True
    stats = learner.update_batches(learner.normalize_batch(batch()), policy_frequency=1)
    assert learner.critic_updates == 4 and learner.actor_updates == 0 and len(stats) == 4
    assert all(torch.equal(v, learner.actor.state_dict()[k]) for k, v in actor.items())
    assert torch.equal(alpha, learner.log_alpha.detach())
    assert any(not torch.equal(v, learner.critics.state_dict()[k]) for k, v in critic.items())
    learner.freeze_policy = False
    learner.update_batches(learner.normalize_batch(batch()), policy_frequency=1)
    assert learner.actor_updates == 4
    assert any(not torch.equal(v, learner.actor.state_dict()[k]) for k, v in actor.items())


def test_a_frozen_actor_normaliser_keeps_its_statistics_while_the_critics_one_updates():
    learner = small_learner()
    learner.freeze_obs_norm = True
    before = {k: v.clone() for k, v in learner.obs_norm.state_dict().items()}
    learner.normalize_batch(batch())
    assert all(torch.equal(v, learner.obs_norm.state_dict()[k]) for k, v in before.items())
    assert int(learner.critic_norm.count) == 4 * 32


def test_the_anchor_pulls_a_moved_actor_back_to_the_starting_actor_and_survives_a_checkpoint():
    from kfa.fastsac.agent import FastSacLearner
    from kfa.fastsac.config import LearnerConfig

    cfg = LearnerConfig(actor_hidden_dims=[16], critic_hidden_dims=[16], num_atoms=11, anchor_weight=100.0, actor_lr=0.05)
    learner = FastSacLearner(cfg, 5, 7, 3, torch.ones(3), torch.zeros(3))
    obs = torch.randn(64, 5, generator=torch.Generator().manual_seed(1))
    learner.set_anchor()
    assert float(learner.anchor_distance(obs).detach()) == 0.0
    with torch.no_grad():
        learner.actor.mean.bias.add_(0.5)  # the actor has moved away from where it started
    moved = float(learner.anchor_distance(obs).detach())
    assert moved > 0.1
    drawn = learner.normalize_batch(batch())
    for _ in range(20):
        stats = learner.update_actor({k: v[0] for k, v in drawn.items()})
    assert float(learner.anchor_distance(obs).detach()) < 0.5 * moved and "Policy/anchor_distance" in stats
    restored = FastSacLearner(cfg, 5, 7, 3, torch.ones(3), torch.zeros(3))
    restored.load_state_dict(learner.state_dict())
    assert torch.allclose(restored.anchor_distance(obs), learner.anchor_distance(obs))


def test_the_log_std_bias_gives_the_asked_initial_log_std():
    from kfa.fastsac.warm_start import log_std_bias

    learner = small_learner()
    with torch.no_grad():
        learner.actor.log_std.bias.fill_(log_std_bias(-3.5, -5.0, 0.0))
    _, log_std = learner.actor.distribution(torch.zeros(2, 5))
    assert torch.allclose(log_std, torch.full_like(log_std, -3.5), atol=1e-6)
    assert log_std_bias(None, -5.0, 0.0) == 0.0  # null: the midpoint, FastSAC's own initial sigma
    with pytest.raises(ConfigError, match="algo.init_log_std"):
        log_std_bias(0.5, -5.0, 0.0)


# -- bad input: one line naming the key or field ----------------------------------------------
def test_a_missing_init_from_fails_in_one_line_with_exit_2_and_writes_nothing(tmp_path):
    out = tmp_path / "run"
    res = run_kfa([*FINETUNE, f"algo.init_from={tmp_path / 'nope.onnx'}", f"hydra.run.dir={out}"], cwd=tmp_path)
    assert res.returncode == 2, res.stderr[-2000:]
    lines = [x for x in res.stderr.splitlines() if "error" in x.lower()]
    assert len(lines) == 1 and "algo.init_from" in lines[0] and "nope.onnx" in lines[0], res.stderr[-2000:]
    assert not out.exists()


@pytest.mark.parametrize("name, content, message", [
    ("policy.onnx", b"not a model", "not a loadable ONNX model"),
    ("weights.bin", b"", "expected a run folder, a checkpoint"),
    ("empty_dir", None, "without model_"),
])
def test_an_unusable_init_from_names_the_file_and_what_was_expected(tmp_path, name, content, message):
    target = tmp_path / name
    if content is None:
        target.mkdir()
    else:
        target.write_bytes(content)
    with pytest.raises(ConfigError, match=message) as err:
        setup_run([*FINETUNE, f"algo.init_from={target}"], tmp_path)
    assert str(target) in str(err.value) and "\n" not in str(err.value)


def test_an_onnx_that_is_not_a_fastsac_actor_is_refused(tmp_path):
    import onnx
    from onnx import TensorProto, helper

    graph = helper.make_graph([helper.make_node("Identity", ["obs"], ["actions"])], "g",
                              [helper.make_tensor_value_info("obs", TensorProto.FLOAT, [1, 154])],
                              [helper.make_tensor_value_info("actions", TensorProto.FLOAT, [1, 154])])
    path = tmp_path / "identity.onnx"
    onnx.save(helper.make_model(graph), str(path))
    from kfa.fastsac.warm_start import read_onnx_actor

    with pytest.raises(ConfigError, match="not a holosoma FastSAC actor export"):
        read_onnx_actor(path)


def test_rsl_ppo_refuses_an_onnx_start_and_says_which_algorithm_takes_it(tmp_path):
    path = tmp_path / "policy.onnx"
    path.write_bytes(b"x")
    with pytest.raises(ConfigError, match="use algo=fast_sac"):
        setup_run(["+experiment=ablation_beyondmimic", "compute=smoke", f"algo.init_from={path}"], tmp_path)


@pytest.mark.parametrize("override, field", [
    ("observation=beyondmimic", "observation"),
    ("algo.actor_hidden_dims=[256,128]", "algo.actor_hidden_dims"),
    ("env.action_scale=0.5", None),  # a different action scale is fine: the import divides by it
    ("env.decimation=2", "control period"),
])
def test_the_released_policy_is_checked_field_by_field_against_the_run(tmp_path, override, field):
    path = released()
    if field is None:
        setup_run([*FINETUNE, f"algo.init_from={path}", override], tmp_path)
        return
    with pytest.raises(ConfigError, match=field) as err:
        setup_run([*FINETUNE, f"algo.init_from={path}", override], tmp_path)
    assert "algo.init_from" in str(err.value) and "\n" not in str(err.value)


def test_a_robot_with_other_gains_is_named_joint_and_value(tmp_path):
    path = released()
    with pytest.raises(ConfigError, match=r"kp\[left_hip_pitch_joint\]"):
        setup_run([*FINETUNE, f"algo.init_from={path}", "robot.actuators.hip_pitch_yaw_waist_yaw.kp=10"], tmp_path)


# -- import fidelity --------------------------------------------------------------------------
def test_the_imported_actor_gives_onnxruntime_s_actions_on_1000_recorded_observations(tmp_path):
    """The released 969 policy in kfa's FastSAC actor: kfa's observation is the one the file
    expects (holosoma's 154-d layout, the baked reference) and the actions agree within 1e-5 rad."""
    from kfa.fastsac.agent import PolicyModule
    from kfa.policies.holosoma_onnx import HolosomaController

    ctx, algo = setup_run([*FINETUNE, f"algo.init_from={released()}"], tmp_path)
    env = ctx.make_env(num_envs=8, training=False)
    try:
        learner = algo._learner(env)
        algo._warm_start(learner, env)
        module, holosoma = PolicyModule(learner), HolosomaController(algo.source_policy, ctx.robot)
        obs_gap = act_gap = 0.0
        seen = 0
        while seen < 1000:
            theirs, frames = holosoma.observation(env)
            ours = env.obs["policy"].astype(np.float32)
            obs_gap = max(obs_gap, float(np.abs(theirs - ours).max()))
            with torch.inference_mode():
                a = module(torch.as_tensor(ours)).numpy()
            act_gap = max(act_gap, float(np.abs(a * env.action_scale - algo.source_policy.run(ours, frames)).max()))
            env.step(a.astype(np.float64))
            seen += env.num_envs
    finally:
        env.close()
    assert obs_gap < 1e-5, obs_gap
    assert act_gap < 1e-5, act_gap


@pytest.mark.slow
def test_a_zero_update_run_from_the_released_policy_evaluates_as_the_file_does(tmp_path):
    """``kfa.eval`` of a run started from the 969 ONNX that never updated reproduces
    ``eval_onnx_policy``'s tracking and recovery numbers for that file."""
    from kfa.launch.eval import main as eval_main

    path = released()
    same_eval = ["eval.num_trials=2", "eval.recovery_trials=4", "eval.video=false", "eval.plot=false", "seed=0"]
    run = tmp_path / "finetuned"
    res = run_kfa([*FINETUNE, f"algo.init_from={path}", "algo.max_steps=2", "algo.learning_starts=10",
                   "algo.max_time_s=null", *same_eval, f"hydra.run.dir={run}"], cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    m = json.loads((run / "metrics.json").read_text())
    assert m["budget"]["gradient_updates"] == 0
    prov = json.loads((run / "provenance.json").read_text())["init_from"]
    import hashlib

    assert prov["sha256"] == hashlib.sha256(path.read_bytes()).hexdigest() and prov["kind"] == "onnx"
    from kfa.policies.holosoma_onnx import load_policy

    assert json.loads(load_policy(run / "policy.onnx").metadata["init_from"])["sha256"] == prov["sha256"]
    assert eval_main([str(run), "--out", str(tmp_path / "again")]) == 0
    ours = json.loads((tmp_path / "again" / "metrics.json").read_text())
    ref = tmp_path / "released"
    res = run_kfa(["+experiment=eval_onnx_policy", f"algo.path={path}", "compute=smoke", "eval.init_noise_scale=0.5",
                   *same_eval, f"hydra.run.dir={ref}"], cwd=tmp_path)
    assert res.returncode == 0, res.stderr[-3000:]
    theirs = json.loads((ref / "metrics.json").read_text())
    assert ours["successes"] == theirs["successes"] and ours["num_trials"] == theirs["num_trials"]
    assert ours["e_mpboe"] == pytest.approx(theirs["e_mpboe"], rel=0.02, abs=1.0)
    for key in ("recovered", "stood"):
        assert ours["recovery"][key] == theirs["recovery"][key], key


# -- rsl_ppo from an rsl_ppo run -------------------------------------------------------------------
@pytest.mark.parametrize("choice", ["source", "preset"])
def test_an_rsl_ppo_warm_start_takes_the_networks_and_the_asked_first_learning_rate(choice, smoke_run, tmp_path):
    ckpt = torch.load(sorted((smoke_run / "train").glob("model_*.pt"))[-1], map_location="cpu", weights_only=False)
    for group in ckpt["optimizer_state_dict"]["param_groups"]:
        group["lr"] = 3.3e-5  # a rate the preset does not have
    source = tmp_path / "model_7.pt"
    torch.save(ckpt, source)
    ctx, algo = setup_run(["+experiment=ablation_beyondmimic", "compute=smoke", f"algo.init_from={source}",
                           f"algo.init_from_learning_rate={choice}"], tmp_path)
    env = ctx.make_env(num_envs=4, training=True)
    try:
        runner = algo.build_runner(env, log_dir=None)
        algo.before_training(runner, env)
    finally:
        env.close()
    preset = float(ctx.cfg.algo.runner.algorithm.learning_rate)
    expected = 3.3e-5 if choice == "source" else preset
    assert preset != 3.3e-5 and runner.alg.learning_rate == pytest.approx(expected)
    assert all(g["lr"] == pytest.approx(expected) for g in runner.alg.optimizer.param_groups)
    for name, value in runner.alg.actor.state_dict().items():
        assert torch.equal(value, ckpt["actor_state_dict"][name]), name
    assert algo.provenance_record()["init_from"]["first_learning_rate"] == pytest.approx(expected)


def test_an_unknown_init_from_learning_rate_is_one_line(smoke_run, tmp_path):
    with pytest.raises(ConfigError) as err:
        setup_run(["+experiment=ablation_beyondmimic", "compute=smoke", f"algo.init_from={smoke_run}",
                   "algo.init_from_learning_rate=last"], tmp_path)
    assert "algo.init_from_learning_rate" in str(err.value) and "'source', 'preset'" in str(err.value)
