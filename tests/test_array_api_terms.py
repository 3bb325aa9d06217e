"""Every registered in-tree reward, termination and observation term gives the same values on
numpy (float64, the CPU backend) and on torch (float32, what the MuJoCo Warp backend hands the
terms) built from the same real MuJoCo state, and stays in torch (no host round trip)."""

import numpy as np
import pytest
import torch

from kfa.env.terms import ObservationManager, RewardManager, TerminationManager
from kfa.registry import REGISTRY

KINDS = ("reward", "termination", "observation")


def _to_torch(a: np.ndarray) -> torch.Tensor:
    t = torch.as_tensor(np.ascontiguousarray(a))
    return t.to(torch.float32) if t.is_floating_point() else t


@pytest.fixture(scope="module")
def states(robot, default_motion):
    """A real state after 25 random control steps in 6 environments, half of them marked as
    recovery episodes, as numpy and as a float32 torch copy."""
    from conftest import compose
    from kfa.env.tracking_env import TrackingEnv, env_config

    cfg = compose(["compute=smoke", "+experiment=kfa"])
    env = TrackingEnv.from_config(robot, default_motion, env_config(cfg.env, num_envs=6, num_threads=1), cfg.reward,
                                  cfg.termination, cfg.observation, cfg.sampler, cfg.init_state, seed=3, recovery=cfg.recovery)
    rng = np.random.default_rng(0)
    for _ in range(25):
        env.advance(rng.normal(0.0, 0.6, (env.num_envs, env.num_actions)))
    s = env.state
    s.recovery_episode[:] = np.arange(env.num_envs) % 2 == 0
    env.close()
    return s, s.map_arrays(_to_torch)


def _in_tree(kind):
    names = [n for n in REGISTRY.names(kind) if REGISTRY.get(kind, n).obj.__module__.startswith("kfa.plugins.")]
    assert names, kind
    return names


@pytest.mark.parametrize("kind,name", [(k, n) for k in KINDS for n in _in_tree(k)])
def test_term_is_the_same_on_numpy_and_torch(states, kind, name):
    np_state, t_state = states
    plugin = REGISTRY.get(kind, name)
    params = plugin.make_params({}, name)
    ref = np.asarray(plugin.obj(np_state, params))
    out = plugin.obj(t_state, params)
    assert isinstance(out, torch.Tensor), f"{name} returned {type(out).__name__} on torch inputs"
    assert tuple(out.shape) == ref.shape
    if kind == "termination":
        np.testing.assert_array_equal(out.numpy(), ref, err_msg=name)
    else:
        assert out.dtype == torch.float32, (name, out.dtype)
        scale = max(1.0, float(np.abs(ref).max()))
        np.testing.assert_allclose(out.numpy(), ref, rtol=1e-4, atol=2e-5 * scale, err_msg=name)


def test_managers_keep_torch_and_agree_with_numpy(states):
    from conftest import compose

    np_state, t_state = states
    cfg = compose(["compute=smoke", "+experiment=kfa"])
    totals = []
    for s in (np_state, t_state):
        r = RewardManager.from_config(cfg.reward, s.num_envs, 0.02)
        t = TerminationManager.from_config(cfg.termination, s.num_envs, 0.02)
        o = ObservationManager.from_config(cfg.observation, np.random.default_rng(0))
        totals.append((r.compute(s), t.compute(s), o.compute(s, noise=False)))
    (r_np, t_np, o_np), (r_t, t_t, o_t) = totals
    assert isinstance(r_t, torch.Tensor) and isinstance(t_t, torch.Tensor)
    np.testing.assert_allclose(r_t.numpy(), r_np, rtol=1e-4, atol=1e-6)
    np.testing.assert_array_equal(t_t.numpy(), t_np)
    for g in o_np:
        assert o_t[g].dtype == torch.float32
        np.testing.assert_allclose(o_t[g].numpy(), o_np[g], rtol=1e-4, atol=1e-4)
    noisy = ObservationManager.from_config(cfg.observation, np.random.default_rng(0)).compute(t_state, noise=True)
    assert all(isinstance(v, torch.Tensor) for v in noisy.values())
    assert not torch.equal(noisy["policy"], o_t["policy"])  # noise drawn on the tensors' device
