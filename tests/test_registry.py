from dataclasses import dataclass

import pytest

from kfa.errors import ConfigError
from kfa.registry import KINDS, REGISTRY, Registry, validate_params


def test_all_kinds_and_in_tree_plugins_are_registered():
    assert set(KINDS) == {"reward", "termination", "observation", "sampler", "init_state", "algorithm", "motion_format",
                          "event", "assist", "clip_sampler"}
    assert REGISTRY.names("assist") == ["hoist"]
    assert REGISTRY.names("clip_sampler") == ["duration_adaptive", "failure_adaptive", "uniform", "weights"]
    assert {"feet_slip", "action_rate", "undesired_contacts"} <= set(REGISTRY.names("reward"))
    assert {"uniform", "beyondmimic_adaptive"} <= set(REGISTRY.names("sampler"))
    assert {"rsl_ppo", "reference_replay"} <= set(REGISTRY.names("algorithm"))
    assert {"gmr_qpos", "beyondmimic", "lafan_csv"} <= set(REGISTRY.names("motion_format"))
    assert {"push", "friction", "action_delay"} <= set(REGISTRY.names("event"))


def test_unknown_name_lists_known_and_closest():
    with pytest.raises(ConfigError) as err:
        REGISTRY.get("reward", "feet_slipp", key="reward.terms.feet_slipp")
    msg = str(err.value)
    assert "unknown reward 'feet_slipp'" in msg and "did you mean 'feet_slip'" in msg and "reward.terms.feet_slipp" in msg


def test_decorator_registration_and_duplicates():
    reg = Registry()
    reg._loaded_kinds = set(reg._plugins)  # a private registry without the in-tree plugins
    reg._entry_points_loaded = True

    @dataclass
    class P:
        gain: float = 1.0

    @reg.register("reward", "mine", params=P)
    def mine(state, p):
        return p.gain

    assert reg.get("reward", "mine").obj is mine
    with pytest.raises(ConfigError, match=r"reward plugin name 'mine' is registered twice: by .*mine \(.*\) and by .*<lambda>"):
        reg.register("reward", "mine")(lambda s, p: 0)
    with pytest.raises(ValueError, match="unknown plugin kind"):
        reg.register("rewards", "x")
    with pytest.raises(TypeError, match="must be a dataclass"):
        reg.register("reward", "y", params=dict)


def test_params_are_typed():
    @dataclass
    class P:
        threshold: float = 8.0
        scale: int = 2

    assert validate_params(P, {"threshold": "3"}, "k").threshold == 3.0
    with pytest.raises(ConfigError, match="k: unknown parameter 'treshold' \\(did you mean 'threshold'\\?\\)"):
        validate_params(P, {"treshold": 3}, "k")
    with pytest.raises(ConfigError, match="k.threshold: expected a number, got 'high'"):
        validate_params(P, {"threshold": "high"}, "k")
    with pytest.raises(ConfigError, match="k.threshold: expected a number, got True"):
        validate_params(P, {"threshold": True}, "k")
    with pytest.raises(ConfigError, match="it takes no parameters"):
        validate_params(None, {"x": 1}, "k")


def test_reading_motion_plugins_does_not_import_the_learning_stack():
    import subprocess
    import sys

    code = ("import sys; from kfa.registry import REGISTRY; REGISTRY.names('motion_format'); "
            "print('rsl_rl' in sys.modules, 'kfa.plugins.algorithm.rsl_ppo' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.split() == ["False", "False"], out.stderr


def test_listing_every_plugin_does_not_import_torch():
    """Algorithm plugins register from torch-free modules; their implementations load on use."""
    import subprocess
    import sys

    code = ("import sys; from kfa.registry import REGISTRY, KINDS; [REGISTRY.names(k) for k in KINDS]; "
            "print(sum(len(REGISTRY.names(k)) for k in KINDS), 'torch' in sys.modules, 'rsl_rl' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    count, torch_loaded, rsl_loaded = out.stdout.split()
    assert int(count) > 50 and (torch_loaded, rsl_loaded) == ("False", "False"), out.stderr


def test_every_kfa_package_is_listed_for_installation():
    """pyproject.toml lists packages explicitly: a new subpackage missing there is absent from a
    non-editable install."""
    from pathlib import Path

    tomllib = pytest.importorskip("tomllib")  # Python 3.11+
    repo = Path(__file__).resolve().parents[1]
    listed = set(tomllib.loads((repo / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    found = {".".join(p.parent.relative_to(repo).parts) for p in (repo / "kfa").rglob("__init__.py")}
    assert found - listed == set()
