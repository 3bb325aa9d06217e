from pathlib import Path

import pytest
from hydra.errors import ConfigCompositionException
from omegaconf.errors import ValidationError

from conftest import compose
from kfa.errors import ConfigError
from kfa.launch.schema import validate_config

EXPERIMENTS = sorted(p.stem for p in (Path(__file__).resolve().parents[1] / "conf" / "experiment").glob("*.yaml"))


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_every_experiment_composes_and_validates(name):
    cfg = compose([f"+experiment={name}"])
    for key in cfg.requires:  # an experiment's mandatory overrides: one line naming each, then validates
        with pytest.raises(ConfigError, match=f"{key}: \\+experiment={name} needs it"):
            validate_config(cfg)
        cfg = compose([f"+experiment={name}", *(f"{k}=given" for k in cfg.requires)])
    validate_config(cfg)
    assert cfg.run_name == name


def test_beyondmimic_experiment_selects_its_plugins():
    cfg = compose(["+experiment=ablation_beyondmimic"])
    assert cfg.sampler.name == "beyondmimic_adaptive" and cfg.algo.name == "rsl_ppo"
    assert cfg.reward.terms.action_rate.weight == -0.1
    assert "feet_slip" not in cfg.reward.terms and "anchor_height_error" in cfg.termination.terms


def test_an_experiment_adds_a_term():
    cfg = compose(["+experiment=beyondmimic_feet_slip_w5"])
    assert cfg.reward.terms.feet_slip.weight == -5.0
    assert cfg.reward.terms.motion_relative_body_position.weight == 1.0  # rest of the set kept


def test_terms_are_addressable_removable_and_addable_from_the_command_line():
    cfg = compose(["+experiment=ablation_beyondmimic", "reward.terms.action_rate.weight=-0.5",
                   "~reward.terms.undesired_contacts",
                   "+reward.terms.knee_rate={type:action_rate,weight:-0.2,joints:['.*_knee_joint']}"])
    validate_config(cfg)
    assert cfg.reward.terms.action_rate.weight == -0.5
    assert "undesired_contacts" not in cfg.reward.terms
    assert cfg.reward.terms.knee_rate.type == "action_rate"


def test_compute_budgets_select_sizes():
    assert compose(["compute=smoke"]).env.num_envs == 8
    gpu = compose(["compute=gpu"])
    assert gpu.env.num_envs == 4096 and gpu.algo.device == "cuda" and gpu.algo.max_iterations == 30000
    assert list(gpu.algo.runner.actor.hidden_dims) == [512, 256, 128]


@pytest.mark.parametrize("override,expected", [
    ("+reward.terms.undesired_contacts.threshhold=3", "did you mean 'threshold'"),
    ("reward.terms.undesired_contacts.threshold=abc", "reward.terms.undesired_contacts.threshold: expected a number, got 'abc'"),
    ("sampler.name=beyondmimic_adaptve", "did you mean 'beyondmimic_adaptive'"),
    ("+reward.terms.feet_slp={weight:-1.0}", "unknown reward 'feet_slp'"),
    ("algo.name=fast_sack", "unknown algorithm 'fast_sack'"),
    ("+sampler.bin_seconds=2", "unknown parameter 'bin_seconds'"),
    ("logger.name=tensorbord", "unknown logger 'tensorbord'"),
    ("+reward.terms.action_rate.joints=.*_knee_joint",
     "reward.terms.action_rate.joints: expected a list of str, got '.*_knee_joint' (write ['.*_knee_joint'])"),
    ("reward.terms.action_rate.weight=true", "reward.terms.action_rate.weight: expected a number, got True"),
    ("+env.num_env=3", "env: unknown parameter 'num_env' (did you mean 'num_envs'?)"),
])
def test_bad_plugin_config_fails_before_simulation(override, expected):
    cfg = compose(["+experiment=ablation_beyondmimic", override])
    with pytest.raises(ConfigError) as err:
        validate_config(cfg)
    assert expected in str(err.value) and "\n" not in str(err.value)


def test_unknown_plugin_lists_known_names():
    cfg = compose(["sampler.name=nope"])
    with pytest.raises(ConfigError, match=r"known: \['beyondmimic_adaptive', 'low_kinetic_energy', 'uniform'\]"):
        validate_config(cfg)


@pytest.mark.parametrize("override", ["seed=1.5", "env.num_envs=abc", "env.num_env=3", "eval.num_trials=x", "sed=3"])
def test_schema_rejects_wrong_types_and_keys_at_compose_time(override):
    with pytest.raises((ConfigCompositionException, ValidationError)):
        compose([override])


@pytest.mark.parametrize("override,expected", [
    ("compute=gpu", "compute.device: 'cuda' requested but torch"),
    ("algo.device=cuda:0", "algo.device: 'cuda:0' requested but torch"),
    ("compute.device=tpu9", "compute.device: 'tpu9' is not a torch device"),
])
def test_a_device_this_torch_lacks_is_one_line(override, expected):
    import torch

    if torch.cuda.is_available() and "cuda" in override + expected:
        pytest.skip("this machine has CUDA: the configured device exists")
    with pytest.raises(ConfigError) as exc:
        validate_config(compose(["+experiment=ablation_beyondmimic", override]))
    assert expected in str(exc.value) and "\n" not in str(exc.value)


def test_backend_auto_without_cuda_is_cpu_mujoco_and_says_so(caplog):
    import logging

    import torch

    from kfa.env.tracking_env import _LOGGED, EnvConfig, resolve_backend

    _LOGGED.clear()
    with caplog.at_level(logging.INFO, logger="kfa"):
        assert resolve_backend(EnvConfig(backend="auto", device="cpu")) == "mujoco"
        assert resolve_backend(EnvConfig(backend="auto", device="cpu")) == "mujoco"
    assert [r.getMessage() for r in caplog.records] == ["env.backend=auto: env.device=cpu, so CPU MuJoCo"]
    assert resolve_backend(EnvConfig(backend="mujoco_warp")) == "mujoco_warp"
    if not torch.cuda.is_available():
        assert resolve_backend(EnvConfig(backend="auto", device="cuda")) == "mujoco"
    gpu = compose(["compute=gpu"])
    assert gpu.env.backend == "auto" and gpu.env.device == "cuda" and compose([]).env.backend == "mujoco"
    with pytest.raises(ConfigError, match=r"^env\.njmax: must be >= 1 \(MuJoCo Warp buffer size per world\), got 0$"):
        validate_config(compose(["compute=smoke", "env.njmax=0"]))
