"""kfa's episode-kind-aware PPO (kfa/plugins/algorithm/_per_kind_ppo.py):
algo.advantage_normalization=per_episode_kind standardises the rollout advantages within tracking
and within recovery transitions; algo.actor_normalizer_episodes=tracking updates the actor's
observation statistics from tracking transitions only."""

import pytest
import torch
from conftest import compose

RECOVER = ["+experiment=ablation_recover", "compute=smoke", "env.num_envs=12"]


def _rollout(cfg, robot, motion, run_dir):
    """One rsl-rl rollout (as OnPolicyRunner.learn collects it) and compute_returns; returns the
    algorithm and the episode kind of every transition, read from the env before each step."""
    from kfa.launch.context import RunContext
    from kfa.launch.schema import validate_config

    spec = validate_config(cfg)
    ctx = RunContext(spec=spec, robot=robot, motion=motion, run_dir=run_dir)
    algo = spec.algo.plugin.obj(spec.algo.params, ctx)
    env = ctx.make_env()
    kinds = []
    try:
        torch.manual_seed(0)
        runner = algo.build_runner(env, log_dir=None)
        obs = runner.env.get_observations()
        with torch.inference_mode():
            for _ in range(runner.cfg["num_steps_per_env"]):
                kinds.append(torch.as_tensor(env.state.recovery_episode).clone())
                actions = runner.alg.act(obs)
                obs, rewards, dones, extras = runner.env.step(actions)
                runner.alg.process_env_step(obs, rewards, dones, extras)
            runner.alg.compute_returns(obs)
    finally:
        env.close()
    return runner.alg, torch.stack(kinds)[..., None]


def _standardised(a):
    return (a - a.mean()) / (a.std() + 1e-8)


def test_each_kind_is_standardised_apart_and_the_rest_is_rsl_rls_ppo(robot, default_motion, tmp_path):
    from rsl_rl.algorithms import PPO

    from kfa.plugins.algorithm._per_kind_ppo import PerKindPPO

    batch, kinds = _rollout(compose(RECOVER), robot, default_motion, tmp_path / "a")
    per_kind, kinds_pk = _rollout(compose([*RECOVER, "algo.advantage_normalization=per_episode_kind"]), robot,
                                  default_motion, tmp_path / "b")
    assert type(batch) is PPO and isinstance(per_kind, PerKindPPO)
    assert torch.equal(kinds, kinds_pk) and torch.equal(per_kind.kinds, kinds)  # what the env said, step by step
    assert 0 < int(kinds.sum()) < kinds.numel()  # both kinds in the rollout
    torch.testing.assert_close(per_kind.storage.returns, batch.storage.returns)  # same rollout, same returns
    a, b = per_kind.storage.advantages, batch.storage.advantages
    for mask in (kinds, ~kinds):
        torch.testing.assert_close(a[mask].mean(), torch.tensor(0.0), atol=1e-5, rtol=0)
        torch.testing.assert_close(a[mask].std(), torch.tensor(1.0), atol=1e-4, rtol=0)
        torch.testing.assert_close(a[mask], _standardised(b[mask]), atol=1e-4, rtol=1e-4)
    assert max(abs(float(b[m].mean())) for m in (kinds, ~kinds)) > 0.05  # rsl-rl's own leaves the kinds apart


def test_tracking_only_actor_statistics_leave_out_the_fallen_observations(robot, default_motion, tmp_path):
    alg, kinds = _rollout(compose([*RECOVER, "algo.actor_normalizer_episodes=tracking"]), robot, default_motion,
                          tmp_path)
    assert not alg.per_kind_advantages  # rsl-rl's own advantages unless asked for
    actor, critic = alg.actor.obs_normalizer, alg.critic.obs_normalizer
    obs = alg.storage.observations.flatten(0, 1)["policy"]
    tracking = obs[~kinds.flatten(0, 1).squeeze(-1)]
    assert 0 < len(tracking) < len(obs)
    alg.update()
    assert int(actor.count) == len(tracking) and int(critic.count) == len(obs)
    torch.testing.assert_close(actor.mean, tracking.mean(0))  # the first update: exactly the tracking batch
    assert not torch.allclose(actor.mean, obs.mean(0))


@pytest.mark.parametrize("override, message", [
    ("algo.actor_normalizer_episodes=recovery",
     r"algo.actor_normalizer_episodes: expected one of \['all', 'tracking'\], got 'recovery'"),
    ("algo.advantage_normalization=per_kind",
     r"algo.advantage_normalization: expected one of \['batch', 'per_episode_kind'\], got 'per_kind'"),
    ("+algo.runner.algorithm.normalize_advantage_per_mini_batch=true",
     r"per_episode_kind standardises whole rollouts: set algo.runner.algorithm.normalize_advantage_per_mini_batch=false"),
])
def test_bad_settings_are_one_line(robot, default_motion, tmp_path, override, message):
    from kfa.errors import ConfigError
    from kfa.launch.context import RunContext
    from kfa.launch.schema import validate_config

    overrides = [*RECOVER, override]
    if "mini_batch" in override:
        overrides.append("algo.advantage_normalization=per_episode_kind")
    spec = validate_config(compose(overrides))
    ctx = RunContext(spec=spec, robot=robot, motion=default_motion, run_dir=tmp_path)
    with pytest.raises(ConfigError, match=message):
        spec.algo.plugin.obj(spec.algo.params, ctx)
