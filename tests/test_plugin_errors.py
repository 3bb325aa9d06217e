"""A misbehaving plugin is named in a one-line error: wrong shape, non-finite values, an exception."""

from dataclasses import dataclass

import numpy as np
import pytest

from conftest import exact_reset
from kfa.env.terms import ObservationManager, RewardManager, TerminationManager
from kfa.errors import ConfigError, PluginError
from kfa.registry import REGISTRY


@dataclass
class P:
    mode: str = "shape"


def _misbehaving(state, p: P):
    n = state.num_envs
    if p.mode == "shape":
        return np.zeros(n + 1)
    if p.mode == "nan":
        out = np.zeros(n)
        out[1] = np.nan
        return out
    if p.mode == "raise":
        return {}["missing"]
    return np.zeros(n)


for kind in ("reward", "termination", "observation"):
    REGISTRY.register(kind, "test_misbehaving", params=P)(_misbehaving)


def _manager(kind, mode, n):
    cfg = {"terms": {"bad": {"type": "test_misbehaving", "mode": mode, **({"weight": 1.0} if kind == "reward" else {})}}}
    if kind == "reward":
        return RewardManager.from_config(cfg, n, 0.02).compute
    if kind == "termination":
        return TerminationManager.from_config(cfg, n, 0.02).compute
    return lambda s: ObservationManager.from_config({"groups": {"policy": cfg}}, np.random.default_rng(0)).compute(s, noise=False)


KEYS = {"reward": "reward.terms.bad", "termination": "termination.terms.bad",
        "observation": "observation.groups.policy.terms.bad"}
CASES = {"shape": "returned shape (4,); expected (3,", "raise": "raised KeyError: 'missing'",
         "nan": "returned non-finite values (NaN or inf) in 1 of 3 environments"}


# a termination's values are truth values (NaN reads as True), so only rewards and observations are checked for NaN
@pytest.mark.parametrize("kind,mode", [(k, m) for k in KEYS for m in CASES if not (k == "termination" and m == "nan")])
def test_misbehaving_plugins_are_named(make_env, kind, mode):
    key, expected = KEYS[kind], CASES[mode]
    s = exact_reset(make_env(num_envs=3), 50)
    with pytest.raises(PluginError) as exc:
        _manager(kind, mode, 3)(s)
    msg = str(exc.value)
    assert msg.startswith(f"{key}: {kind} plugin '_misbehaving' (test_plugin_errors)") and expected in msg
    assert "\n" not in msg


def test_a_name_clash_with_an_in_tree_plugin_names_both_sides():
    REGISTRY.names("reward")  # in-tree rewards loaded

    def feet_slip(state, p):
        return np.zeros(state.num_envs)

    with pytest.raises(ConfigError, match=r"reward plugin name 'feet_slip' is registered twice: by "
                                          r"kfa.plugins.reward.feet_slip.feet_slip \(kfa-humanoid\) and by .*feet_slip"):
        REGISTRY.register("reward", "feet_slip")(feet_slip)


@pytest.mark.parametrize("kind,mode", [("reward", "nan"), ("observation", "nan"), ("reward", "shape")])
def test_misbehaving_plugins_are_named_on_torch_states_too(make_env, kind, mode):
    """On a torch state (the MuJoCo Warp backend) a numpy plugin's result is converted, and the
    finiteness check, queued per manager (one device sync), still names the term."""
    import torch

    s = exact_reset(make_env(num_envs=3), 50).map_arrays(lambda a: torch.as_tensor(a))
    with pytest.raises(PluginError) as exc:
        _manager(kind, mode, 3)(s)
    msg = str(exc.value)
    assert msg.startswith(f"{KEYS[kind]}: {kind} plugin '_misbehaving' (test_plugin_errors)") and CASES[mode] in msg


def test_a_nan_term_is_named_even_when_its_weight_is_zero(make_env):
    """The reward manager checks all its terms' values at once per step, each term's own values
    (not the weighted sum): a NaN term is named even when its weight is zero."""
    s = exact_reset(make_env(num_envs=3), 50)
    cfg = {"terms": {"fine": {"type": "test_misbehaving", "mode": "ok", "weight": 1.0},
                     "bad": {"type": "test_misbehaving", "mode": "nan", "weight": 0.0}}}
    with pytest.raises(PluginError, match=r"^reward\.terms\.bad: .*returned non-finite values \(NaN or inf\) in 1 of 3"):
        RewardManager.from_config(cfg, 3, 0.02).compute(s)
    cfg["terms"]["bad"]["mode"] = "ok"
    assert np.all(RewardManager.from_config(cfg, 3, 0.02).compute(s) == 0.0)
