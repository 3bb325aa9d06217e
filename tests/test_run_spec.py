"""The run spec: validation returns one frozen, typed record that every consumer reads."""

from __future__ import annotations

import dataclasses

import pytest

from conftest import compose
from kfa.env.recovery import RecoveryConfig
from kfa.env.terms import Term
from kfa.env.tracking_env import EnvConfig, TrackingEnv
from kfa.errors import ConfigError
from kfa.evaluation.config import EvalConfig
from kfa.evaluation.recovery import training_generation
from kfa.launch.context import RunContext
from kfa.launch.schema import validate_config
from kfa.launch.spec import RunSpec
from kfa.registry import Choice


def test_validation_returns_one_frozen_typed_spec():
    spec = validate_config(compose(["+experiment=kfa", "compute=smoke", "seed=7", "env.num_envs=3"]))
    assert isinstance(spec, RunSpec) and spec.seed == 7 and spec.run_name == "kfa"
    assert isinstance(spec.env, EnvConfig) and spec.env.num_envs == 3
    assert isinstance(spec.eval, EvalConfig) and isinstance(spec.recovery, RecoveryConfig)
    assert spec.recovery.p_reference < 1.0 and spec.algo.plugin.name == "rsl_ppo"
    assert spec.sampler.plugin.kind == "sampler" and dataclasses.is_dataclass(spec.sampler.params)
    assert spec.init_state.plugin.name == "reference" and spec.logger == "none"
    assert isinstance(spec.reward, tuple) and all(isinstance(t, Term) for t in spec.reward)
    assert {t.name for t in spec.reward} == set(spec.cfg.reward.terms)  # every configured term, built
    assert all(isinstance(t, Term) for t in spec.termination) and set(spec.observation) == set(spec.cfg.observation.groups)
    assert isinstance(spec.recovery.fallen, Choice) and spec.recovery.fallen.plugin.name == "grsi"
    with pytest.raises(dataclasses.FrozenInstanceError):
        spec.seed = 1


def test_run_context_envs_read_the_spec_without_parsing_it_again(robot, default_motion):
    spec = validate_config(compose(["+experiment=kfa", "compute=smoke"]))
    ctx = RunContext(spec=spec, robot=robot, motion=default_motion, run_dir=None)
    assert ctx.cfg is spec.cfg
    env = ctx.make_env(num_envs=2, training=False)
    try:
        assert env.recovery is spec.recovery  # the spec's own object, not a re-parsed copy
        assert [t.fn for t in env.rewards.terms] == [t.fn for t in spec.reward]
        assert all(a is b for a, b in zip(env.rewards.terms, spec.reward))  # the spec's terms, not rebuilt
        assert all(a is b for a, b in zip(env.observations.groups["policy"], spec.observation["policy"]))
        assert env.cfg.num_envs == 2 and spec.env.num_envs == 8  # the override made a copy; the spec is as checked
        assert env.cfg.backend == "mujoco" and env.sampler is not None
    finally:
        env.close()


@pytest.mark.parametrize("override, message", [
    ("compute.fast_sac.batch_size=0", "compute.fast_sac.batch_size: must be >= 1, got 0"),
    ("eval.recovered_termination=no_such_test", "eval.recovered_termination"),
])
def test_plugin_declared_and_named_keys_are_checked_with_the_run(override, message):
    with pytest.raises(ConfigError, match=message.replace(".", r"\.")):
        validate_config(compose(["compute=smoke", override]))


def test_held_out_states_follow_what_the_fallen_source_declares():
    spec = validate_config(compose(["+experiment=kfa", "compute=smoke", "recovery.fallen.seed=5",
                                    "+recovery.fallen.generate.timeout=4.0"]))
    generate, seed = training_generation(spec.recovery)
    assert seed == 5 and generate == {"timeout": 4.0}
    tracking = validate_config(compose(["+experiment=ablation_beyondmimic", "compute=smoke"]))
    assert training_generation(tracking.recovery) == ({}, None)


def test_the_env_takes_checked_inputs_and_names_a_config_node_given_instead(robot, default_motion):
    spec = validate_config(compose(["+experiment=kfa", "compute=smoke"]))
    with pytest.raises(TypeError, match=r"TrackingEnv: sampler must be checked .*TrackingEnv\.from_config"):
        TrackingEnv(robot, default_motion, spec.env, spec.reward, spec.termination, spec.observation,
                    dict(spec.cfg.sampler), spec.init_state)
    with pytest.raises(TypeError, match="TrackingEnv: recovery must be checked"):
        TrackingEnv(robot, default_motion, spec.env, spec.reward, spec.termination, spec.observation,
                    spec.sampler, spec.init_state, recovery=RecoveryConfig(p_reference=0.5, fallen={"name": "grsi"}))
    with pytest.raises(ConfigError, match=r"unknown sampler 'no_such' \(sampler\.name\)"):
        TrackingEnv.from_config(robot, default_motion, spec.env, spec.cfg.reward, spec.cfg.termination,
                                spec.cfg.observation, {"name": "no_such"}, spec.cfg.init_state)
