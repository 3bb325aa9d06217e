"""What makes the paper's action-rate weights mean what they meant under PPO: an initial std per
joint matched to FastSAC's (algo.init_std_joint_reach) and penalty weights ramped in (ramp_steps)."""

import numpy as np
import pytest
import torch
from conftest import compose


def _ppo(cfg, robot, motion, run_dir):
    from kfa.launch.context import RunContext
    from kfa.launch.schema import validate_config
    from kfa.registry import REGISTRY

    ctx = RunContext(spec=validate_config(cfg), robot=robot, motion=motion, run_dir=run_dir)
    plugin, params = REGISTRY.named("algorithm", cfg.algo, "algo")
    return ctx, plugin.obj(params, ctx)


@pytest.mark.parametrize("std_type", ["scalar", "log"])
def test_the_initial_std_per_joint_is_the_joint_reach_times_the_factor(robot, default_motion, tmp_path, std_type):
    cfg = compose(["compute=smoke", "algo.init_std_joint_reach=0.082", "env.action_scale=0.5",
                   f"+algo.runner.actor.distribution_cfg.std_type={std_type}"])
    ctx, algo = _ppo(cfg, robot, default_motion, tmp_path)
    env = ctx.make_env(num_envs=2)
    try:
        runner = algo.build_runner(env, log_dir=None)
        algo.set_initial_std(runner, env)
        dist = runner.alg.actor.distribution
        obs = runner.env.get_observations()
        runner.alg.actor(obs.to(runner.device), stochastic_output=True)
        std = dist.std.detach().cpu().numpy()[0]
    finally:
        env.close()
    expected = 0.082 * robot.joint_reach / 0.5
    np.testing.assert_allclose(std, expected, rtol=1e-5)
    ankle = [i for i, n in enumerate(robot.joint_names) if "ankle_roll" in n]
    assert std[ankle].max() < 0.05 < std.max()  # the ankles' small ranges get a small std


def test_no_factor_keeps_rsl_rls_init_std(robot, default_motion, tmp_path):
    cfg = compose(["compute=smoke"])
    ctx, algo = _ppo(cfg, robot, default_motion, tmp_path)
    env = ctx.make_env(num_envs=2)
    try:
        runner = algo.build_runner(env, log_dir=None)
        assert torch.allclose(runner.alg.actor.distribution.std_param, torch.full((29,), 0.5))
    finally:
        env.close()


def test_a_ramped_penalty_grows_linearly_in_training_and_is_whole_in_evaluation(make_env):
    from conftest import exact_reset

    from kfa.env.terms import RewardManager

    env = make_env(num_envs=2)
    s = exact_reset(env, 100)
    s.action = np.ones_like(s.action)  # action rate = 29 in every env
    cfg = {"terms": {"ramped": {"type": "action_rate", "weight": -1.0, "ramp_steps": 4},
                     "whole": {"type": "action_rate", "weight": -1.0}}}
    train, evaluation = RewardManager.from_config(cfg, 2, env.dt), RewardManager.from_config(cfg, 2, env.dt, training=False)
    got = []
    for _ in range(6):
        before = {k: v.copy() for k, v in train.episode_sums.items()}
        train.compute(s)
        got.append([float(train.episode_sums[k][0] - before[k][0]) / (-29 * env.dt) for k in ("ramped", "whole")])
        evaluation.compute(s)
    np.testing.assert_allclose(got, [[0.0, 1], [0.25, 1], [0.5, 1], [0.75, 1], [1, 1], [1, 1]])
    np.testing.assert_allclose(evaluation.episode_sums["ramped"], evaluation.episode_sums["whole"])


def test_a_bad_ramp_is_one_line():
    from kfa.env.terms import RewardManager
    from kfa.errors import ConfigError

    with pytest.raises(ConfigError, match=r"reward.terms.a.ramp_steps: must be >= 0, got -3"):
        RewardManager.from_config({"terms": {"a": {"type": "action_rate", "weight": -1.0, "ramp_steps": -3}}}, 1, 0.02)
